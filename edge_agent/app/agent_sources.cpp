// The sensor agent's inputs (see agent_sources.hpp).

#include "agent_sources.hpp"

#include <fstream>
#include <memory>
#include <utility>

#include "cooptraj/common/error.hpp"
#include "cooptraj/gnss/ins_csv.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/gnss_io/pcap_source.hpp"
#include "cooptraj/gnss_io/serial_source.hpp"
#include "cooptraj/gnss_io/socket_sources.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/lidar_io/pcap_packet_source.hpp"
#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"
#include "cooptraj/lidar_io/udp_packet_source.hpp"
#include "cooptraj/sensor_bag/bag_sources.hpp"

namespace cooptraj::edge {

namespace fs = std::filesystem;

/// A file the config names must exist: one clear error naming key and path.
fs::path existing(const fs::path& path, const char* key) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw IoError(std::string(key) + ": no such file '" + path.string() + "'");
  return path;
}

/// A rosbag2 bag (directory or .db3) the config names must exist.
fs::path existing_bag(const fs::path& path, const char* key) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(std::string(key) + ": no such bag '" + path.string() + "'");
  return path;
}

// ---------------------------------------------------------------- LiDAR input --

namespace {

lidar::DecoderConfig decoder_config(const LidarSection& s, lidar::VelodyneModel model) {
  lidar::DecoderConfig dc;
  dc.model = model;
  dc.return_selection = s.return_mode;
  // The reference driver's conventions, as decode-lidar and detect use by default.
  dc.azimuth_interpolation = lidar::AzimuthInterpolation::kNebulaCompatible;
  dc.time_source = s.time_source;
  dc.min_range_m = s.min_range_m;
  dc.max_range_m = s.max_range_m;
  return dc;
}

}  // namespace

std::unique_ptr<lidar_io::PacketSource> open_lidar(const LidarSection& s, const fs::path& data_dir) {
  if (s.input == LidarSection::Input::kRosbag2) {
    return std::make_unique<lidar_io::Rosbag2PacketSource>(
        existing_bag(config::resolve_path(data_dir, s.path), "lidar.path"), s.topic);
  }
  if (s.input == LidarSection::Input::kPcap) {
    lidar_io::PcapSourceConfig pc;
    pc.port = static_cast<std::uint16_t>(s.port);
    pc.real_time = false;  // paced on the shared timeline instead
    return std::make_unique<lidar_io::PcapPacketSource>(existing(config::resolve_path(data_dir, s.path), "lidar.path"),
                                                        pc);
  }
  lidar_io::UdpSourceConfig uc;
  uc.bind_address = s.bind_address;
  uc.port = static_cast<std::uint16_t>(s.port == 0 ? 2368 : s.port);
  uc.multicast_group = s.multicast_group;
  uc.receive_buffer_bytes = s.receive_buffer_bytes;
  return std::make_unique<lidar_io::UdpPacketSource>(uc);
}

// ----------------------------------------------------------------- GNSS input --

/// The stamp that places a GNSS sample on the data's timeline (receipt, else sensor time).
std::optional<TimestampNs> sample_stamp(const gnss::GnssSample& s) {
  if (s.has_receive_time) return s.receive_stamp_ns;
  if (s.has_sensor_time) return s.sensor_stamp_ns;
  return std::nullopt;
}


namespace {

/// The text of an INS CSV table recorded as a rosbag2 RawBytes stream.
std::string ins_csv_text(gnss_io::ByteSource& source) {
  std::string text;
  gnss_io::ByteChunk chunk;
  while (!source.at_end()) {
    const Status s = source.read(chunk, 0);
    if (s) {
      text.append(chunk.bytes.begin(), chunk.bytes.end());
    } else if (s.code() == StatusCode::kIoError) {
      throw IoError("gnss.path: " + source.describe() + ": " + s.message());
    }
  }
  return text;
}

class InsCsvSource final : public GnssSampleSource {
 public:
  /// Reads the table file `path`.
  InsCsvSource(const fs::path& path, const gnss::InsCsvConfig& config)
      : InsCsvSource(path, std::make_unique<std::ifstream>(path), config) {}
  /// Reads a table held in memory (the chunks of a recording); `name` names it.
  InsCsvSource(const fs::path& name, std::string text, const gnss::InsCsvConfig& config)
      : InsCsvSource(name, std::make_unique<std::istringstream>(text), config) {
    text_ = std::move(text);
    in_memory_ = true;
  }
  std::optional<gnss::GnssSample> next() override {
    while (auto r = reader_.next()) {
      if (r->is_ok()) {
        if (recording_ && !recorded_) record(sample_stamp(r->value()));
        return std::move(r->value());
      }
      warn_.warn("{}: {}", path_.string(), r->status().message());
    }
    ended_ = true;
    return std::nullopt;
  }
  [[nodiscard]] bool ended() const override { return ended_; }
  [[nodiscard]] bool live() const override { return false; }
  [[nodiscard]] std::string describe() const override { return "ins csv " + path_.string(); }
  [[nodiscard]] std::uint64_t problems() const override { return reader_.stats().malformed; }

 private:
  InsCsvSource(const fs::path& path, std::unique_ptr<std::istream> in, const gnss::InsCsvConfig& config)
      : path_(path), in_(std::move(in)), reader_((check_open(), *in_), config, path.string()),
        warn_(log::get("edge_agent")) {}
  void check_open() const {
    if (!*in_) throw IoError("gnss.path: cannot open '" + path_.string() + "'");
  }
  /// A table has no arrival times: it is recorded as it is, in chunks, at its first fix's time.
  void record(std::optional<TimestampNs> first_stamp_ns) {
    recorded_ = true;
    const TimestampNs stamp_ns = first_stamp_ns.value_or(clock_->now_ns());
    if (in_memory_) {
      gnss_io::MemoryByteSource memory({gnss_io::ByteChunk{{text_.begin(), text_.end()}, false, 0, 0}});
      record_all(memory, stamp_ns);
    } else {
      gnss_io::FileByteSource file(path_, 64 * 1024);  // a second reader: the table is never held in memory
      record_all(file, stamp_ns);
    }
  }
  void record_all(gnss_io::ByteSource& source, TimestampNs stamp_ns) {
    gnss_io::ByteChunk c;
    while (!source.at_end()) {
      const Status s = source.read(c, 0);
      if (s) recording_->check((*recording_)->add_gnss_chunk(c, stamp_ns));
      if (s.code() == StatusCode::kIoError) break;
    }
  }
  fs::path path_;
  std::string text_;  ///< a table from a recording
  bool in_memory_ = false;
  std::unique_ptr<std::istream> in_;
  bool recorded_ = false;
  gnss::InsCsvReader reader_;
  log::RateLimitedLogger warn_;
  bool ended_ = false;
};

class StreamSource final : public GnssSampleSource {
 public:
  StreamSource(std::unique_ptr<gnss_io::ByteSource> source, gnss::StreamDecoderConfig config, bool live)
      : source_(std::move(source)), config_(std::move(config)), live_(live), warn_(log::get("edge_agent")) {}
  std::optional<gnss::GnssSample> next() override {
    while (ready_.empty() && !ended_) {
      if (source_->at_end()) {
        finish();
        break;
      }
      const Status s = source_->read(chunk_, 100 * kNsPerMs);
      if (s.code() == StatusCode::kIoError) {
        ++io_errors_;
        warn_.warn("{}: {}", source_->describe(), s.message());
        if (!live_) finish();
        continue;
      }
      if (!s) {
        if (live_) return std::nullopt;
        continue;
      }
      auto& decoder = decoders_.try_emplace(chunk_.stream_id, config_).first->second;
      samples_.clear();
      problems_.clear();
      decoder.push(chunk_.bytes, chunk_.has_receive_time, chunk_.receive_stamp_ns, samples_, &problems_);
      if (recording_) {
        // A chunk without an arrival time (a log file) is placed on the data's
        // timeline by the first fix it completes, else next to the previous chunk.
        if (!samples_.empty()) {
          if (const auto t = sample_stamp(samples_.front())) bag_stamp_ns_ = *t;
        }
        recording_->check((*recording_)->add_gnss_chunk(chunk_, bag_stamp_ns_ > 0 ? bag_stamp_ns_ : clock_->now_ns()));
      }
      take();
    }
    if (ready_.empty()) return std::nullopt;
    gnss::GnssSample s = std::move(ready_.front());
    ready_.erase(ready_.begin());
    return s;
  }
  [[nodiscard]] bool ended() const override { return ended_ && ready_.empty(); }
  [[nodiscard]] bool live() const override { return live_; }
  [[nodiscard]] std::string describe() const override { return source_->describe(); }
  [[nodiscard]] gnss_io::SourceDamage damage() const override { return source_->damage(); }
  [[nodiscard]] std::uint64_t problems() const override {
    std::uint64_t n = io_errors_;
    for (const auto& [id, d] : decoders_) {
      const auto st = d.stats();
      n += st.bad_checksum + st.truncated + st.malformed;
    }
    return n;
  }

 private:
  void take() {
    for (const auto& p : problems_) warn_.warn("{}: {}", source_->describe(), p.status.to_string());
    for (auto& s : samples_) ready_.push_back(std::move(s));
  }
  void finish() {
    for (auto& [id, d] : decoders_) {
      samples_.clear();
      problems_.clear();
      d.finish(&samples_, &problems_);
      take();
    }
    ended_ = true;
  }
  std::unique_ptr<gnss_io::ByteSource> source_;
  gnss::StreamDecoderConfig config_;
  bool live_;
  log::RateLimitedLogger warn_;
  std::map<std::uint32_t, gnss::StreamDecoder> decoders_;
  gnss_io::ByteChunk chunk_;
  std::vector<gnss::GnssSample> samples_;
  std::vector<gnss::DecodeProblem> problems_;
  std::vector<gnss::GnssSample> ready_;
  std::uint64_t io_errors_ = 0;
  bool ended_ = false;
  TimestampNs bag_stamp_ns_ = 0;  ///< recording: bag time of chunks without an arrival time
};


}  // namespace

std::unique_ptr<GnssSampleSource> open_gnss(const GnssSection& s, const fs::path& data_dir) {
  using Input = GnssSection::Input;
  if (s.format == GnssSection::Format::kInsCsv && (s.input == Input::kFile || s.input == Input::kRosbag2)) {
    const fs::path path = config::resolve_path(data_dir, s.path);
    if (s.input == Input::kRosbag2) {
      sensor_bag::BagByteSource bag(existing_bag(path, "gnss.path"), s.topic);
      return std::make_unique<InsCsvSource>(path, ins_csv_text(bag), s.ins);
    }
    return std::make_unique<InsCsvSource>(existing(path, "gnss.path"), s.ins);
  }
  gnss::StreamDecoderConfig dc;
  dc.format = stream_format(s.format);
  dc.novatel.imu_rate_hz = s.imu_rate_hz;
  dc.ins_csv = s.ins;
  std::unique_ptr<gnss_io::ByteSource> bytes;
  bool live = true;
  if (s.input == Input::kFile) {
    bytes = std::make_unique<gnss_io::FileByteSource>(existing(config::resolve_path(data_dir, s.path), "gnss.path"));
    live = false;
  } else if (s.input == Input::kRosbag2) {
    bytes = std::make_unique<sensor_bag::BagByteSource>(existing_bag(config::resolve_path(data_dir, s.path), "gnss.path"),
                                                        s.topic);
    live = false;
  } else if (s.input == Input::kPcap) {
    bytes = std::make_unique<gnss_io::PcapByteSource>(existing(config::resolve_path(data_dir, s.path), "gnss.path"),
                                                      gnss_io::PcapSourceConfig{static_cast<std::uint16_t>(s.port)});
    live = false;
  } else if (s.input == Input::kUdp) {
    gnss_io::UdpConfig uc;
    uc.port = static_cast<std::uint16_t>(s.port == 0 ? 3001 : s.port);
    bytes = std::make_unique<gnss_io::UdpByteSource>(uc);
  } else if (s.input == Input::kTcp) {
    gnss_io::TcpClientConfig tc;
    tc.host = s.host;
    tc.port = static_cast<std::uint16_t>(s.port == 0 ? 3001 : s.port);
    bytes = std::make_unique<gnss_io::TcpClientByteSource>(tc);
  } else {
    bytes = std::make_unique<gnss_io::SerialByteSource>(gnss_io::SerialConfig{s.device, s.baud});
  }
  return std::make_unique<StreamSource>(std::move(bytes), dc, live);
}


// ------------------------------------------------------------------ CAN input --

can::DbcDatabase load_dbc(const fs::path& path) {
  std::ifstream in(existing(path, "can.dbc"));
  can::DbcDatabase db = can::parse_dbc(in, path.string());
  if (db.messages.empty()) throw IoError("can.dbc: '" + path.string() + "' defines no messages (BO_)");
  return db;
}

lidar::VelodyneDecoder make_decoder(const LidarSection& s) {
  const auto model = lidar::parse_model(s.model);
  if (!model) throw ConfigError("lidar.model: unknown model '" + s.model + "'");
  lidar::Calibration calibration =
      s.calibration.empty()
          ? lidar::default_calibration(*model)
          : lidar_io::load_calibration_file(existing(s.calibration, "lidar.calibration"),
                                            *model);
  return lidar::VelodyneDecoder(decoder_config(s, *model), std::move(calibration));
}

lidar::AssemblerConfig assembler_config(const LidarSection& s) {
  lidar::AssemblerConfig ac;
  ac.cut_angle_deg = s.scan_phase_deg;
  ac.cut_on_packet_boundary = true;  // as decode-lidar and detect (tier4/nebula)
  return ac;
}

PoseBufferConfig pose_buffer_config(const GnssSection& s) {
  PoseBufferConfig pc;
  pc.capacity = s.buffer_samples;
  pc.max_extrapolation_ns = s.max_extrapolation_ns;
  pc.max_gap_ns = s.max_gap_ns;
  return pc;
}

/// T_map_body of a surveyed agent, or nullopt without a fixed_pose section.
std::optional<Pose3D> fixed_pose_in_map(const FixedPoseSection& f, const geodesy::MapFrame& map_frame) {
  if (!f.enabled) return std::nullopt;
  Result<Pose> p = map_frame.body_pose_in_map(f.position, gnss::deg_to_rad(f.roll_deg), gnss::deg_to_rad(f.pitch_deg),
                                              gnss::deg_to_rad(f.yaw_deg));
  if (!p) throw ConfigError("fixed_pose: cannot be placed in the map frame: " + p.status().message());
  return to_pose3d(*p);
}

}  // namespace cooptraj::edge
