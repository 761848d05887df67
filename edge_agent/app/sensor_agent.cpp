#include "sensor_agent.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include <spdlog/fmt/fmt.h>

#include "cooptraj/camera/camera.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/can/vehicle_state.hpp"
#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/geometry.hpp"
#include "cooptraj/edge/detection_stage.hpp"
#include "cooptraj/edge/pose_buffer.hpp"
#include "cooptraj/gnss/ego_state.hpp"
#include "cooptraj/gnss/ins_csv.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"
#include "cooptraj/gnss_io/pcap_source.hpp"
#include "cooptraj/gnss_io/serial_source.hpp"
#include "cooptraj/gnss_io/socket_sources.hpp"
#include "cooptraj/lidar/deskew.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/lidar_io/pcap_packet_source.hpp"
#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"
#include "cooptraj/lidar_io/udp_packet_source.hpp"
#include "cooptraj/sensor_bag/bag_sources.hpp"
#include "cooptraj/sensor_bag/sensor_recorder.hpp"

namespace cooptraj::edge {
namespace {

namespace fs = std::filesystem;
using Steady = std::chrono::steady_clock;

TimestampNs wall_now_ns() { return SystemClock().now_ns(); }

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

/// Raw sensor recording shared by the driver threads; the first error is logged once.
class Recording {
 public:
  explicit Recording(std::unique_ptr<sensor_bag::SensorRecorder> recorder) : recorder_(std::move(recorder)) {}
  /// Counts and logs (once) a failed write; packets the format cannot hold are only counted.
  void check(const Status& s) {
    if (s || s.code() == StatusCode::kInvalidArgument || s.code() == StatusCode::kOutOfRange) return;
    if (!failed_.exchange(true)) {
      log::get("edge_agent")->error("raw sensor recording stopped: {} (the bag keeps what was committed)", s.message());
    }
  }
  sensor_bag::SensorRecorder& operator*() { return *recorder_; }
  sensor_bag::SensorRecorder* operator->() { return recorder_.get(); }
  [[nodiscard]] bool failed() const { return failed_.load(); }

 private:
  std::unique_ptr<sensor_bag::SensorRecorder> recorder_;
  std::atomic<bool> failed_{false};
};

// ------------------------------------------------------------ replay timeline --

/// One timeline for every replayed source: each reports its first stamp, the
/// earliest maps to the start instant, and stamps are due at
/// start + (stamp - first) / speed.
class ReplayTimeline {
 public:
  ReplayTimeline(double speed, int participants, TimestampNs start_at_ns)
      : speed_(speed), waiting_for_(participants), start_at_ns_(start_at_ns) {}

  /// Reports this source's first stamp (nullopt: it has none) and blocks until
  /// every source has; false when a stop was requested meanwhile.
  bool arrive(std::optional<TimestampNs> first_stamp_ns) {
    std::unique_lock lock(mutex_);
    if (first_stamp_ns && (!first_ns_ || *first_stamp_ns < *first_ns_)) first_ns_ = first_stamp_ns;
    if (--waiting_for_ <= 0) {
      start_wall_ns_ = start_at_ns_ > 0 ? start_at_ns_ : wall_now_ns();
      released_ = true;
      cv_.notify_all();
    }
    while (!released_) {
      if (app::StopSignal::requested()) return false;
      cv_.wait_for(lock, std::chrono::milliseconds(50));
    }
    lock.unlock();
    if (start_at_ns_ > 0) {
      const TimestampNs wait_ns = start_at_ns_ - wall_now_ns();
      if (wait_ns > 0 && app::StopSignal::sleep_for(std::chrono::nanoseconds(wait_ns))) return false;
    }
    return !app::StopSignal::requested();
  }

  /// Sleeps until `stamp_ns` is due (at once with speed 0); false on a stop request.
  bool wait_until_due(TimestampNs stamp_ns) {
    if (speed_ <= 0 || !first_ns_) return !app::StopSignal::requested();
    const auto due_ns =
        start_wall_ns_ + static_cast<DurationNs>(static_cast<double>(stamp_ns - *first_ns_) / speed_);
    const TimestampNs now_ns = wall_now_ns();
    if (due_ns > now_ns) return !app::StopSignal::sleep_for(std::chrono::nanoseconds(due_ns - now_ns));
    return !app::StopSignal::requested();
  }

  /// True for data before the replay's start (source.skip into the recording).
  bool before_start(TimestampNs stamp_ns) const { return skip_ns_ > 0 && first_ns_ && stamp_ns < *first_ns_ + skip_ns_; }
  void set_skip(DurationNs skip_ns) { skip_ns_ = skip_ns; }

  /// Sets how many sources will arrive (before any does).
  void set_participants(int participants) {
    std::lock_guard lock(mutex_);
    waiting_for_ = participants;
  }

 private:
  double speed_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int waiting_for_;
  TimestampNs start_at_ns_;
  std::optional<TimestampNs> first_ns_;
  DurationNs skip_ns_ = 0;
  TimestampNs start_wall_ns_ = 0;
  bool released_ = false;
};

// --------------------------------------------------------------- shared state --

/// Counters every thread updates; read by the heartbeat.
struct AgentCounters {
  std::atomic<std::uint64_t> lidar_packets{0};
  std::atomic<std::uint64_t> lidar_bad_packets{0};
  std::atomic<std::uint64_t> lidar_kernel_drops{0};
  std::atomic<std::uint64_t> rotations{0};
  std::atomic<std::uint64_t> rotations_partial_skipped{0};
  std::atomic<std::uint64_t> rotations_dropped_queue{0};
  std::atomic<std::uint64_t> rotations_dropped_no_pose{0};
  std::atomic<std::uint64_t> detections_published{0};
  std::atomic<std::uint64_t> publish_failures{0};
  std::atomic<std::uint64_t> detect_ns_total{0};
  std::atomic<std::uint64_t> detect_ns_max{0};
  std::atomic<std::uint64_t> gnss_samples{0};
  std::atomic<std::uint64_t> gnss_bad{0};       ///< positions the ego-state builder rejected (no fix, NaN)
  std::atomic<std::uint64_t> gnss_problems{0};  ///< malformed rows, bad checksums, truncated messages
  std::atomic<std::uint64_t> ego_published{0};
  std::atomic<std::uint64_t> poses_rejected{0};
  std::atomic<std::uint64_t> pose_duplicates{0};
  std::atomic<std::uint64_t> can_frames{0};
  std::atomic<std::uint64_t> can_bad{0};
  std::atomic<std::uint64_t> can_rejected{0};      ///< bad log lines / short socket reads (the bus counts them)
  std::atomic<std::uint64_t> lidar_source_errors{0};  ///< truncated records, read errors (the source counts them)
  std::atomic<std::uint64_t> vehicle_published{0};
};

/// The pose buffer shared by the GNSS thread (writer) and the detection thread.
class SharedPoses {
 public:
  explicit SharedPoses(PoseBufferConfig config) : buffer_(config) {}

  Status add(TimestampNs stamp_ns, const Pose3D& pose, bool lossless) {
    std::unique_lock lock(mutex_);
    // As fast as possible: wait for the detection thread to use up old poses
    // instead of evicting ones it still needs.
    while (lossless && buffer_.full() && !consumer_done_ && !app::StopSignal::requested()) {
      cv_.wait_for(lock, std::chrono::milliseconds(20));
    }
    Status s = buffer_.add(stamp_ns, pose);
    cv_.notify_all();
    return s;
  }

  /// Waits up to `timeout` until `stamp_ns` is no longer ahead of the data
  /// (or the GNSS source ended), then looks it up.
  Result<Pose3D> wait_and_lookup(TimestampNs stamp_ns, DurationNs timeout_ns) {
    std::unique_lock lock(mutex_);
    const auto deadline = Steady::now() + std::chrono::nanoseconds(timeout_ns);
    cv_.wait_until(lock, deadline, [&] {
      const PoseCoverage c = buffer_.coverage(stamp_ns);
      return producer_done_ || app::StopSignal::requested() ||
             (c != PoseCoverage::kAfterNewest && c != PoseCoverage::kEmpty);
    });
    return buffer_.at(stamp_ns);
  }

  /// Looks up without waiting (deskew motion).
  Result<Pose3D> lookup(TimestampNs stamp_ns) {
    std::lock_guard lock(mutex_);
    return buffer_.at(stamp_ns);
  }

  void trim_before(TimestampNs stamp_ns) {
    std::lock_guard lock(mutex_);
    buffer_.trim_before(stamp_ns);
    cv_.notify_all();
  }
  void producer_done() {
    std::lock_guard lock(mutex_);
    producer_done_ = true;
    cv_.notify_all();
  }
  void consumer_done() {
    std::lock_guard lock(mutex_);
    consumer_done_ = true;
    cv_.notify_all();
  }
  PoseBufferStats stats() {
    std::lock_guard lock(mutex_);
    return buffer_.stats();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  PoseBuffer buffer_;
  bool producer_done_ = false;
  bool consumer_done_ = false;
};

/// One rotation on its way to detection.
struct RotationJob {
  lidar::Rotation rotation;
  TimestampNs receive_ns = 0;  ///< receipt (recorded or live) of the packet that completed it
};

dds::QosProfile qos(const std::string& name) { return dds::parse_qos_profile(name); }

// ---------------------------------------------------------------- LiDAR input --

lidar::DecoderConfig decoder_config(const LidarSection& s, lidar::VelodyneModel model) {
  lidar::DecoderConfig dc;
  dc.model = model;
  dc.return_selection = s.return_mode == "last"   ? lidar::ReturnSelection::kLast
                        : s.return_mode == "dual" ? lidar::ReturnSelection::kDual
                                                  : lidar::ReturnSelection::kStrongest;
  // The reference driver's conventions, as decode-lidar and detect use by default.
  dc.azimuth_interpolation = lidar::AzimuthInterpolation::kNebulaCompatible;
  dc.time_source = s.time_source == "sensor" ? lidar::PacketTimeSource::kSensorTopOfHour
                                             : lidar::PacketTimeSource::kReceipt;
  dc.min_range_m = s.min_range_m;
  dc.max_range_m = s.max_range_m;
  return dc;
}

std::unique_ptr<lidar_io::PacketSource> open_lidar(const LidarSection& s, const fs::path& data_dir) {
  if (s.input == "rosbag2") {
    return std::make_unique<lidar_io::Rosbag2PacketSource>(
        existing_bag(app::resolve_path(data_dir, s.path), "lidar.path"), s.topic);
  }
  if (s.input == "pcap") {
    lidar_io::PcapSourceConfig pc;
    pc.port = static_cast<std::uint16_t>(s.port);
    pc.real_time = false;  // paced on the shared timeline instead
    return std::make_unique<lidar_io::PcapPacketSource>(existing(app::resolve_path(data_dir, s.path), "lidar.path"),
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

/// GNSS samples from a CSV table or a byte stream.
class GnssSampleSource {
 public:
  virtual ~GnssSampleSource() = default;
  /// The next sample; nullopt when none is ready now (or the input ended: `ended()`).
  virtual std::optional<gnss::GnssSample> next() = 0;
  [[nodiscard]] virtual bool ended() const = 0;
  [[nodiscard]] virtual bool live() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Decode problems so far (malformed rows, bad checksums, truncated messages).
  [[nodiscard]] virtual std::uint64_t problems() const = 0;
  /// Records the raw bytes read from now on (before the first next()).
  void record_to(Recording* recording) { recording_ = recording; }

 protected:
  Recording* recording_ = nullptr;
};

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
    const TimestampNs stamp_ns = first_stamp_ns.value_or(wall_now_ns());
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
        recording_->check((*recording_)->add_gnss_chunk(chunk_, bag_stamp_ns_ > 0 ? bag_stamp_ns_ : wall_now_ns()));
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

gnss::InsCsvConfig ins_csv_config(const GnssSection& s) {
  gnss::InsCsvConfig c;
  using F = gnss::InsCsvConfig::TimeFormat;
  c.time_format = s.ins_time == "unix" ? F::kUnixSeconds : s.ins_time == "unix_ns" ? F::kUnixNanoseconds : F::kGpsSeconds;
  c.angle_unit = s.ins_angles == "rad" ? gnss::InsCsvConfig::AngleUnit::kRadians : gnss::InsCsvConfig::AngleUnit::kDegrees;
  c.heading_convention = s.ins_heading == "enu" ? gnss::InsCsvConfig::HeadingConvention::kEnuYaw
                                                : gnss::InsCsvConfig::HeadingConvention::kAzimuth;
  c.pitch_convention = s.ins_pitch == "nose_down" ? gnss::InsCsvConfig::PitchConvention::kNoseDownPositive
                                                  : gnss::InsCsvConfig::PitchConvention::kNoseUpPositive;
  return c;
}

std::unique_ptr<GnssSampleSource> open_gnss(const GnssSection& s, const fs::path& data_dir) {
  if (s.format == "ins_csv") {
    const fs::path path = app::resolve_path(data_dir, s.path);
    if (s.input == "rosbag2") {
      sensor_bag::BagByteSource bag(existing_bag(path, "gnss.path"), s.topic);
      return std::make_unique<InsCsvSource>(path, ins_csv_text(bag), ins_csv_config(s));
    }
    return std::make_unique<InsCsvSource>(existing(path, "gnss.path"), ins_csv_config(s));
  }
  gnss::StreamDecoderConfig dc;
  dc.format = s.format == "novatel" ? gnss::StreamFormat::kNovatel
              : s.format == "nmea"  ? gnss::StreamFormat::kNmea
                                    : gnss::StreamFormat::kAuto;
  dc.novatel.imu_rate_hz = s.imu_rate_hz;
  std::unique_ptr<gnss_io::ByteSource> bytes;
  bool live = true;
  if (s.input == "file") {
    bytes = std::make_unique<gnss_io::FileByteSource>(existing(app::resolve_path(data_dir, s.path), "gnss.path"));
    live = false;
  } else if (s.input == "rosbag2") {
    bytes = std::make_unique<sensor_bag::BagByteSource>(existing_bag(app::resolve_path(data_dir, s.path), "gnss.path"),
                                                        s.topic);
    live = false;
  } else if (s.input == "pcap") {
    bytes = std::make_unique<gnss_io::PcapByteSource>(existing(app::resolve_path(data_dir, s.path), "gnss.path"),
                                                      gnss_io::PcapSourceConfig{static_cast<std::uint16_t>(s.port)});
    live = false;
  } else if (s.input == "udp") {
    gnss_io::UdpConfig uc;
    uc.port = static_cast<std::uint16_t>(s.port == 0 ? 3001 : s.port);
    bytes = std::make_unique<gnss_io::UdpByteSource>(uc);
  } else if (s.input == "tcp") {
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

lidar::VelodyneDecoder make_decoder(const LidarSection& s, const fs::path& config_dir) {
  const auto model = lidar::parse_model(s.model);
  if (!model) throw ConfigError("lidar.model: unknown model '" + s.model + "'");
  lidar::Calibration calibration =
      s.calibration.empty()
          ? lidar::default_calibration(*model)
          : lidar_io::load_calibration_file(existing(app::resolve_path(config_dir, s.calibration), "lidar.calibration"),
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

// -------------------------------------------------------------------- outputs --

/// The agent's DDS writers (created after every source opened).
class DdsAgentOutput final : public AgentOutput {
 public:
  DdsAgentOutput(const EdgeAgentConfig& config, const fs::path& config_dir)
      : participant_(
            dds::Participant::create(app::participant_config(config.dds, config_dir, "edge_agent/" + config.agent.id))),
        detections_(*participant_, config.sensors.topics.detections, qos(config.sensors.qos.detections)),
        ego_(*participant_, config.sensors.topics.ego_state, qos(config.sensors.qos.ego_state)),
        vehicle_(*participant_, config.sensors.topics.vehicle_state, qos(config.sensors.qos.vehicle_state)),
        status_(*participant_, config.sensors.topics.agent_status, qos(config.sensors.qos.agent_status)) {
    if (config.sensors.camera_enabled) {
      image_ = std::make_unique<dds::Publisher<CompressedImage>>(*participant_, config.sensors.topics.camera_image,
                                                                 qos(config.sensors.qos.camera_image));
    }
  }
  Status detections(const DetectionArray& m, TimestampNs stamp_ns) override { return detections_.publish(m, stamp_ns); }
  Status ego_state(const EgoState& m, TimestampNs stamp_ns) override { return ego_.publish(m, stamp_ns); }
  Status vehicle_state(const VehicleState& m, TimestampNs stamp_ns) override { return vehicle_.publish(m, stamp_ns); }
  Status status(const AgentStatus& m, TimestampNs stamp_ns) override { return status_.publish(m, stamp_ns); }
  Status image(const CompressedImage& m, TimestampNs stamp_ns) override {
    return image_ ? image_->publish(m, stamp_ns) : Status::ok();
  }
  [[nodiscard]] std::size_t matched_readers() const override {
    return static_cast<std::size_t>(std::max(0, detections_.matched_readers()));
  }
  [[nodiscard]] std::string describe() const override {
    return fmt::format("{} domain {}", dds::to_string(participant_->vendor()), participant_->domain_id());
  }

 private:
  std::unique_ptr<dds::Participant> participant_;
  dds::Publisher<DetectionArray> detections_;
  dds::Publisher<EgoState> ego_;
  dds::Publisher<VehicleState> vehicle_;
  dds::Publisher<AgentStatus> status_;
  std::unique_ptr<dds::Publisher<CompressedImage>> image_;  ///< with a camera section
};

/// Collects what an offline run publishes.
class MemoryAgentOutput final : public AgentOutput {
 public:
  explicit MemoryAgentOutput(std::string agent_id) { recording_.agent_id = std::move(agent_id); }
  Status detections(const DetectionArray& m, TimestampNs) override { return keep(recording_.detections, m); }
  Status ego_state(const EgoState& m, TimestampNs) override { return keep(recording_.ego_states, m); }
  Status vehicle_state(const VehicleState& m, TimestampNs) override { return keep(recording_.vehicle_states, m); }
  Status status(const AgentStatus&, TimestampNs) override { return Status::ok(); }
  Status image(const CompressedImage&, TimestampNs) override { return Status::ok(); }
  [[nodiscard]] std::size_t matched_readers() const override { return 1; }
  [[nodiscard]] std::string describe() const override { return "memory (offline)"; }
  AgentRecording take() {
    std::lock_guard lock(mutex_);
    return std::move(recording_);
  }

 private:
  template <typename T>
  Status keep(std::vector<T>& to, const T& message) {
    std::lock_guard lock(mutex_);
    to.push_back(message);
    return Status::ok();
  }
  std::mutex mutex_;
  AgentRecording recording_;
};

/// Counter values at the previous heartbeat, for its rates.
struct Snapshot {
  std::uint64_t rotations = 0, ego = 0, can = 0, detections = 0, dropped = 0;
  TimestampNs at_ns = 0;
};

/// The running agent: sources, detector, DDS writers and what its threads share.
/// Everything is opened in the constructor, so a missing file or a bad setting
/// fails before anything is published.
class SensorAgent {
 public:
  /// `offline`: lossless and as fast as possible, refusing live inputs (process_agent_offline).
  SensorAgent(const EdgeAgentConfig& config, const fs::path& config_dir, bool offline);
  /// Runs the threads until the replay ended (live: until a stop signal), then
  /// lingers; everything goes to `output`, which must outlive the call.
  int run(AgentOutput& output);
  /// LiDAR rotations assembled and dropped so far.
  [[nodiscard]] std::uint64_t rotations() const { return counters_.rotations.load(); }
  [[nodiscard]] std::uint64_t rotations_dropped() const {
    return counters_.rotations_dropped_queue.load() + counters_.rotations_dropped_no_pose.load();
  }

 private:
  void lidar_loop();      ///< packets -> rotations -> queue (drops whole rotations when detection is behind)
  void gnss_loop();       ///< samples -> ego states (published) + pose buffer
  void can_loop();        ///< frames -> vehicle states (at most one per publish_period)
  void detection_loop();  ///< rotation -> pose -> (deskew) -> boxes -> DetectionArray
  void camera_loop();     ///< frames -> JPEG -> published and recorded (until the other sources end)
  void send_status();     ///< one AgentStatus
  /// A surveyed agent's EgoState at `sensor_ns` / `receive_ns` (data time: once per status period).
  void publish_fixed_ego(TimestampNs sensor_ns, TimestampNs receive_ns);
  void log_summary();
  [[nodiscard]] int replay_sources() const {
    return (lidar_live_ ? 0 : 1) + (gnss_source_ && !gnss_live_ ? 1 : 0) + (can_bus_ && !can_live_ ? 1 : 0);
  }

  const EdgeAgentConfig& config_;
  const SensorConfig& sc_;
  std::shared_ptr<spdlog::logger> logger_ = log::get("edge_agent");
  fs::path data_dir_;
  bool offline_;                      ///< process_agent_offline: no DDS, no waiting, no heartbeat
  bool lossless_;                     ///< speed 0 or offline: nothing is dropped, the sources wait instead
  geodesy::MapFrame map_frame_;
  Pose T_base_lidar_;
  lidar::VelodyneDecoder decoder_;
  lidar::RotationAssembler assembler_;
  std::unique_ptr<lidar_io::PacketSource> lidar_source_;
  bool lidar_live_;
  DetectionStage detector_;
  std::unique_ptr<GnssSampleSource> gnss_source_;
  bool gnss_live_;
  std::optional<Pose3D> fixed_T_map_body_;
  SystemClock system_clock_;
  std::unique_ptr<can::DbcDatabase> dbc_;
  std::unique_ptr<can::VehicleStateMapper> mapper_;
  std::unique_ptr<can_io::CanBus> can_bus_;
  can::StampSource can_stamp_ = can::StampSource::kSensorElseReceive;
  bool can_live_;
  AgentOutput* output_ = nullptr;      ///< set by run()
  std::unique_ptr<Recording> recording_;  ///< record: the raw sensor streams (not offline)
  std::unique_ptr<camera::Camera> camera_;  ///< camera section (not offline)
  std::atomic<bool> camera_stop_{false};
  std::atomic<std::uint64_t> camera_frames_{0};
  std::atomic<std::uint64_t> camera_failures_{0};
  AgentCounters counters_;
  SharedPoses poses_;
  dds::BoundedQueue<RotationJob> rotations_;
  std::atomic<bool> lidar_done_{false};
  std::atomic<bool> gnss_done_{false};
  std::atomic<bool> can_done_{false};
  std::atomic<bool> detection_done_{false};
  ReplayTimeline timeline_;
  TimestampNs next_fixed_ego_ns_ = 0;  ///< data time of the next fixed-pose EgoState
  std::mt19937_64 fault_rng_;          ///< fault.pose_noise (detection thread only)
  std::normal_distribution<double> pose_noise_{0.0, 1.0};
  AgentStatus heartbeat_;
  Snapshot previous_;
};

SensorAgent::SensorAgent(const EdgeAgentConfig& config, const fs::path& config_dir, bool offline)
    : config_(config),
      sc_(config.sensors),
      data_dir_(app::resolve_path(config_dir, config.source.data_dir)),
      offline_(offline),
      lossless_(offline || config.source.speed <= 0),
      map_frame_(app::map_frame_config(config.map_frame)),
      T_base_lidar_(make_pose(config.agent.lidar_mount)),
      decoder_(make_decoder(sc_.lidar, config_dir)),
      assembler_(assembler_config(sc_.lidar)),
      lidar_source_(open_lidar(sc_.lidar, data_dir_)),
      lidar_live_(sc_.lidar.input == "udp"),
      detector_(sc_.detection),
      gnss_source_(sc_.gnss.input == "none" ? nullptr : open_gnss(sc_.gnss, data_dir_)),
      gnss_live_(gnss_source_ && gnss_source_->live()),
      fixed_T_map_body_(fixed_pose_in_map(sc_.fixed_pose, map_frame_)),
      can_live_(sc_.can.input == "socketcan"),
      poses_(pose_buffer_config(sc_.gnss)),
      rotations_(sc_.lidar.queue_rotations),
      timeline_(offline ? 0.0 : config.source.speed, replay_sources(), offline ? 0 : config.source.start_at_ns) {
  if (sc_.can.input != "none") {
    dbc_ = std::make_unique<can::DbcDatabase>(load_dbc(app::resolve_path(config_dir, sc_.can.dbc)));
    const auto mapping = config::load_file<can::VehicleStateConfig>(
        existing(app::resolve_path(config_dir, sc_.can.mapping), "can.mapping"), sc_.can.mapping_section);
    mapper_ = std::make_unique<can::VehicleStateMapper>(mapping, *dbc_);
    (void)can::parse_stamp_source(sc_.can.stamp, can_stamp_);
    if (sc_.can.input == "rosbag2") {
      can_bus_ = std::make_unique<sensor_bag::BagCanBus>(existing_bag(app::resolve_path(data_dir_, sc_.can.path), "can.path"),
                                                         sc_.can.topic);
    } else if (sc_.can.input == "log") {
      can_io::LogBusConfig lc;
      lc.speed = 0.0;  // paced on the shared timeline instead
      can_bus_ = std::make_unique<can_io::LogBus>(existing(app::resolve_path(data_dir_, sc_.can.path), "can.path"), lc,
                                                  system_clock_);
    } else {
      can_io::SocketCanConfig cc;
      cc.interface = sc_.can.interface;
      can_bus_ = std::make_unique<can_io::SocketCanBus>(cc, system_clock_);
    }
  }
  // The timeline counted the CAN log before it was opened: count it again.
  timeline_.set_participants(replay_sources());
  gnss_done_ = gnss_source_ == nullptr;
  can_done_ = can_bus_ == nullptr;

  if (offline_ && (lidar_live_ || gnss_live_ || can_live_)) {
    throw ConfigError("agent " + config.agent.id + ": offline processing needs recorded inputs, but " +
                      (lidar_live_ ? "lidar.input is udp" : gnss_live_ ? "gnss.input is live" : "can.input is socketcan") +
                      " (record the drive first, e.g. with the agent's record section)");
  }
  heartbeat_.header.agent_id = config.agent.id;
  heartbeat_.header.frame_id = "status";
  heartbeat_.agent_kind = config.agent.kind == "rsu" ? AgentKind::kRsu : AgentKind::kCav;
  heartbeat_.clock_offset_ns = sc_.clock_offset_ns;
  timeline_.set_skip(offline_ ? 0 : config.source.skip_ns);
  if (sc_.camera_enabled && !offline_) {
    camera::CameraConfig cc = sc_.camera;
    const bool device = cc.source.rfind("/dev/", 0) == 0 ||
                        (!cc.source.empty() && std::all_of(cc.source.begin(), cc.source.end(), ::isdigit));
    if (!device) cc.source = existing(app::resolve_path(data_dir_, cc.source), "camera.source").string();
    camera_ = std::make_unique<camera::Camera>(cc, system_clock_);
  }
  fault_rng_.seed(sc_.fault.seed);
  if (sc_.fault.pose_noise_m > 0 || sc_.fault.pose_noise_deg > 0 || sc_.fault.extra_latency_ns > 0) {
    logger_->warn("fault injection: pose noise {:.2f} m / {:.2f} deg, extra latency {:.0f} ms", sc_.fault.pose_noise_m,
                  sc_.fault.pose_noise_deg, static_cast<double>(sc_.fault.extra_latency_ns) * 1e-6);
  }
  // Last: the bag directory is created only once every source opened.
  if (!offline_ && !sc_.record.directory.empty()) {
    sensor_bag::SensorRecorderConfig rc;
    rc.directory = sc_.record.directory;
    rc.topic_prefix = sc_.record.topic_prefix.empty() ? "/" + config.agent.id : sc_.record.topic_prefix;
    rc.split.max_bag_size_bytes = sc_.record.max_bag_size_bytes;
    rc.split.max_bag_duration_ns = sc_.record.max_bag_duration_ns;
    rc.lidar_frame_id = config.agent.lidar_frame_id;
    recording_ = std::make_unique<Recording>(std::make_unique<sensor_bag::SensorRecorder>(rc));
    if (gnss_source_) gnss_source_->record_to(recording_.get());
    logger_->info("recording the raw sensor streams to {} ({}, {}, {})", rc.directory.string(),
                  (*recording_)->lidar_topic(), (*recording_)->gnss_topic(), (*recording_)->can_topic());
  }
}

int SensorAgent::run(AgentOutput& output) {
  output_ = &output;
  logger_->info("agent {} ({}) on {}: lidar {}, gnss {}, can {}", config_.agent.id, config_.agent.kind,
                output.describe(), lidar_source_->describe(),
                gnss_source_ ? gnss_source_->describe() : std::string("fixed pose"),
                can_bus_ ? can_bus_->name() : std::string("none"));
  const auto wait_step = std::chrono::milliseconds(20);
  for (DurationNs waited = 0; !offline_ && output.matched_readers() == 0 && waited < config_.wait_for_subscribers_ns;
       waited += std::chrono::nanoseconds(wait_step).count()) {
    if (app::StopSignal::sleep_for(wait_step)) return exit_code::kOk;
  }
  if (!offline_ && output.matched_readers() == 0) {
    logger_->warn("no subscriber to {} yet; publishing anyway", sc_.topics.detections);
  }
  previous_.at_ns = wall_now_ns();
  std::thread lidar_thread([this] { lidar_loop(); });
  std::thread gnss_thread;
  if (gnss_source_) gnss_thread = std::thread([this] { gnss_loop(); });
  std::thread can_thread;
  if (can_bus_) can_thread = std::thread([this] { can_loop(); });
  std::thread detection_thread([this] { detection_loop(); });
  std::thread camera_thread;
  if (camera_) camera_thread = std::thread([this] { camera_loop(); });

  // Heartbeat on this thread until the replay has ended (live: until stopped).
  const bool live = lidar_live_ || gnss_live_ || can_live_;
  TimestampNs next_status_ns = wall_now_ns();
  if (offline_) {  // every source ends on its own; several agents may run in one process
    lidar_thread.join();
    if (gnss_thread.joinable()) gnss_thread.join();
    if (can_thread.joinable()) can_thread.join();
    detection_thread.join();
    log_summary();
    if (decoder_.stats().data_packets == 0) {
      throw IoError("lidar.path: no Velodyne data packet decoded from " + lidar_source_->describe());
    }
    return exit_code::kOk;
  }
  TimestampNs next_commit_ns = wall_now_ns() + sc_.record.commit_interval_ns;
  while (!app::StopSignal::requested()) {
    if (!live && detection_done_ && gnss_done_ && can_done_) break;
    if (wall_now_ns() >= next_status_ns) {
      send_status();
      next_status_ns += config_.status_period_ns;
    }
    if (recording_ && wall_now_ns() >= next_commit_ns) {  // bounds what a crash loses
      recording_->check((*recording_)->commit());
      next_commit_ns += sc_.record.commit_interval_ns;
    }
    app::StopSignal::sleep_for(std::chrono::milliseconds(20));
  }
  // The replay is over: stop the threads still reading.
  camera_stop_ = true;
  if (camera_thread.joinable()) camera_thread.join();
  const bool stop_requested = app::StopSignal::requested();
  if (!stop_requested) app::StopSignal::request();
  lidar_thread.join();
  if (gnss_thread.joinable()) gnss_thread.join();
  if (can_thread.joinable()) can_thread.join();
  detection_thread.join();
  if (recording_) {
    recording_->check((*recording_)->close());
    const auto rs = (*recording_)->stats();
    logger_->info("recorded {}: {} scans ({} packets, {} not recordable), {} GNSS chunks ({} bytes), {} CAN frames "
                  "({} not recordable), {} camera images{}",
                  (*recording_)->directory().string(), rs.lidar_scans, rs.lidar_packets, rs.lidar_not_recordable,
                  rs.gnss_chunks, rs.gnss_bytes, rs.can_frames, rs.can_not_recordable, rs.camera_images,
                  rs.first_error ? "" : "; stopped: " + rs.first_error.message());
  }
  send_status();
  log_summary();
  if (!stop_requested && config_.linger_ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(config_.linger_ns));
  if (decoder_.stats().data_packets == 0 && !lidar_live_) {
    throw IoError("lidar.path: no Velodyne data packet decoded from " + lidar_source_->describe());
  }
  return exit_code::kOk;
}

void SensorAgent::lidar_loop() {
  log::RateLimitedLogger warn(logger_);
  std::vector<lidar::LidarPoint> points;
  std::vector<lidar::Rotation> done;
  std::optional<lidar_io::RawPacket> pending;
  if (!lidar_live_) {
    while (!pending && !lidar_source_->finished()) pending = lidar_source_->next();
    if (!timeline_.arrive(pending ? std::optional(pending->stamp_ns) : std::nullopt)) pending.reset();
  }
  std::uint64_t last_kernel_drops = 0;
  TimestampNs last_packet_ns = 0;
  auto enqueue = [&](lidar::Rotation&& r, TimestampNs receive_ns) {
    counters_.rotations.fetch_add(1);
    if (sc_.lidar.complete_only && !r.complete) {
      counters_.rotations_partial_skipped.fetch_add(1);
      return;
    }
    if (lossless_) {
      while (rotations_.size() >= sc_.lidar.queue_rotations && !app::StopSignal::requested()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    }
    if (!rotations_.push(RotationJob{std::move(r), receive_ns})) {
      counters_.rotations_dropped_queue.fetch_add(1);
      warn.warn("detection is behind: dropped a whole rotation ({} so far)", counters_.rotations_dropped_queue.load());
    }
  };
  while (!app::StopSignal::requested()) {
    std::optional<lidar_io::RawPacket> packet = std::move(pending);
    pending.reset();
    if (!packet) {
      if (lidar_source_->finished()) break;
      packet = lidar_source_->next();
      if (!packet) continue;
    }
    if (!lidar_live_ && timeline_.before_start(packet->stamp_ns)) continue;
    if (!lidar_live_ && !timeline_.wait_until_due(packet->stamp_ns)) break;
    counters_.lidar_packets.fetch_add(1);
    if (recording_) recording_->check((*recording_)->add_lidar_packet(*packet));
    points.clear();
    const Status s = decoder_.decode(packet->bytes, packet->stamp_ns, points);
    if (!s) {
      counters_.lidar_bad_packets.fetch_add(1);
      warn.warn("{}: packet at {} ns rejected: {}", lidar_source_->describe(), packet->stamp_ns, s.to_string());
    }
    assembler_.add(points, done);
    if (recording_ && !done.empty()) recording_->check((*recording_)->end_scan(done.front().cloud.stamp_ns));
    for (auto& r : done) enqueue(std::move(r), packet->stamp_ns);
    done.clear();
    last_packet_ns = packet->stamp_ns;
    const lidar_io::PacketSourceStats ss = lidar_source_->stats();
    counters_.lidar_source_errors.store(ss.truncated + ss.errors);
    const auto drops = ss.dropped;
    if (drops > last_kernel_drops) {
      counters_.lidar_kernel_drops.store(drops);
      last_kernel_drops = drops;
    }
  }
  // The last partial rotation: on the recording's timeline when replaying (a wall-clock stamp would
  // pull a data-clock server to the present), at its arrival when live.
  if (auto last = assembler_.flush(); last && !app::StopSignal::requested()) {
    enqueue(std::move(*last), lidar_live_ || last_packet_ns == 0 ? wall_now_ns() : last_packet_ns);
  }
  const lidar_io::PacketSourceStats ss = lidar_source_->stats();
  counters_.lidar_source_errors.store(ss.truncated + ss.errors);
  lidar_done_ = true;
}

void SensorAgent::gnss_loop() {
  log::RateLimitedLogger warn(logger_);
  gnss::EgoStateConfig ec;
  ec.stamp = sc_.gnss.stamp == "receive" ? gnss::StampSource::kReceive : gnss::StampSource::kSensor;
  ec.agent_id = config_.agent.id;
  gnss::EgoStateBuilder builder(ec, map_frame_);
  std::optional<gnss::GnssSample> pending;
  std::optional<TimestampNs> last_ego_ns;
  if (!gnss_live_) {
    while (!pending && !gnss_source_->ended()) pending = gnss_source_->next();
    std::optional<TimestampNs> first;
    if (pending) first = sample_stamp(*pending);
    if (!timeline_.arrive(first)) pending.reset();
  }
  while (!app::StopSignal::requested()) {
    std::optional<gnss::GnssSample> sample = std::move(pending);
    pending.reset();
    if (!sample) {
      if (gnss_source_->ended()) break;
      sample = gnss_source_->next();
      if (!sample) continue;
    }
    if (!gnss_live_) {
      // Skipping into the recording, GNSS starts a second early: the first rotations need poses from before.
      if (const auto t = sample_stamp(*sample); t && timeline_.before_start(*t + kNsPerSecond)) continue;
      if (const auto t = sample_stamp(*sample); t && !timeline_.wait_until_due(*t)) break;
    }
    counters_.gnss_samples.fetch_add(1);
    counters_.gnss_problems.store(gnss_source_->problems());
    auto out = builder.add(*sample);
    if (!out) continue;  // auxiliary message, merged into the next position
    if (!out->is_ok()) {
      counters_.gnss_bad.fetch_add(1);
      warn.warn("{}: {} sample rejected: {}", gnss_source_->describe(), sample->message,
                out->status().to_string());
      continue;
    }
    const gnss::EgoOutput& e = out->value();
    // Receivers send several position logs per epoch (INSPVAX + BESTPOS):
    // the first of an epoch is used, the rest are expected and skipped
    // quietly; a stamp going back is bad input.
    if (last_ego_ns && e.stamp_ns <= *last_ego_ns) {
      if (e.stamp_ns == *last_ego_ns) {
        counters_.pose_duplicates.fetch_add(1);
      } else {
        counters_.poses_rejected.fetch_add(1);
        warn.warn("{}: {} at {} ns is older than the last fix ({} ns): skipped", gnss_source_->describe(),
                  e.source_message, e.stamp_ns, *last_ego_ns);
      }
      continue;
    }
    last_ego_ns = e.stamp_ns;
    if (const Status s = output_->ego_state(e.state, e.stamp_ns); s) {
      counters_.ego_published.fetch_add(1);
    } else {
      counters_.publish_failures.fetch_add(1);
      warn.warn("ego state publish failed: {}", s.to_string());
    }
    if (!e.has_map_pose || !e.has_heading) continue;
    if (const Status s = poses_.add(e.stamp_ns, to_pose3d(e.T_map_body), lossless_); !s) {
      counters_.poses_rejected.fetch_add(1);
      warn.warn("{}: pose not buffered: {}", gnss_source_->describe(), s.to_string());
    }
  }
  counters_.gnss_problems.store(gnss_source_->problems());
  poses_.producer_done();
  gnss_done_ = true;
}

void SensorAgent::can_loop() {
  log::RateLimitedLogger warn(logger_);
  const can::DbcDecoder can_decoder(*dbc_);
  std::optional<can::CanFrame> pending;
  if (!can_live_) {
    while (!pending && !can_bus_->at_end()) {
      auto r = can_bus_->receive(0);
      if (r) pending = std::move(r.value());
    }
    if (!timeline_.arrive(pending ? std::optional(pending->receive_stamp_ns) : std::nullopt)) pending.reset();
  }
  std::optional<TimestampNs> last_published_ns;
  std::uint32_t sequence = 0;
  while (!app::StopSignal::requested()) {
    std::optional<can::CanFrame> frame = std::move(pending);
    pending.reset();
    if (!frame) {
      if (can_bus_->at_end()) break;
      auto r = can_bus_->receive(100 * kNsPerMs);
      if (!r) {
        if (r.status().code() != StatusCode::kUnavailable) {
          counters_.can_bad.fetch_add(1);
          warn.warn("{}: {}", can_bus_->name(), r.status().to_string());
        }
        continue;
      }
      frame = std::move(r.value());
    }
    counters_.can_rejected.store(can_bus_->counters().rejected);
    if (!can_live_ && timeline_.before_start(frame->receive_stamp_ns)) continue;
    if (!can_live_ && !timeline_.wait_until_due(frame->receive_stamp_ns)) break;
    counters_.can_frames.fetch_add(1);
    if (recording_) recording_->check((*recording_)->add_can_frame(*frame));
    const auto stamp = can::select_stamp(can_stamp_, frame->sensor_stamp_ns, frame->receive_stamp_ns);
    if (!stamp || frame->error) continue;
    const auto decoded = can_decoder.decode(*frame);
    if (!decoded) {
      if (decoded.status().code() != StatusCode::kNotFound) counters_.can_bad.fetch_add(1);
      continue;
    }
    if (!mapper_->update(*decoded, stamp, frame->receive_stamp_ns) || !mapper_->has_speed()) continue;
    if (last_published_ns && *stamp - *last_published_ns < sc_.can.publish_period_ns) continue;
    VehicleState state = mapper_->state();
    state.header.agent_id = config_.agent.id;
    state.header.sequence_number = sequence++;
    if (const Status s = output_->vehicle_state(state, state.header.sensor_stamp_ns); s) {
      counters_.vehicle_published.fetch_add(1);
      last_published_ns = *stamp;
    } else {
      counters_.publish_failures.fetch_add(1);
      warn.warn("vehicle state publish failed: {}", s.to_string());
    }
  }
  counters_.can_rejected.store(can_bus_->counters().rejected);
  can_done_ = true;
}

void SensorAgent::detection_loop() {
  log::RateLimitedLogger warn(logger_);
  std::uint32_t sequence = 0;
  while (!app::StopSignal::requested()) {
    if (!rotations_.wait(std::chrono::milliseconds(50))) {
      if (lidar_done_ && rotations_.size() == 0) break;
      continue;
    }
    std::optional<RotationJob> job = rotations_.pop();
    if (!job) continue;
    lidar::PointCloud& cloud = job->rotation.cloud;
    const TimestampNs stamp_ns = cloud.stamp_ns;
    const TimestampNs gnss_ns = stamp_ns - sc_.clock_offset_ns;
    Pose3D T_map_body;
    if (fixed_T_map_body_) {
      T_map_body = *fixed_T_map_body_;
    } else {
      Result<Pose3D> p = poses_.wait_and_lookup(gnss_ns, sc_.gnss.wait_for_pose_ns);
      if (!p) {
        counters_.rotations_dropped_no_pose.fetch_add(1);
        warn.warn("rotation at {} ns dropped: {}", stamp_ns, p.status().message());
        continue;
      }
      T_map_body = *p;
      poses_.trim_before(gnss_ns - 2 * kNsPerSecond);
    }
    if (sc_.fault.pose_noise_m > 0 || sc_.fault.pose_noise_deg > 0) {  // robustness runs: a poor localisation
      T_map_body.x += pose_noise_(fault_rng_) * sc_.fault.pose_noise_m;
      T_map_body.y += pose_noise_(fault_rng_) * sc_.fault.pose_noise_m;
      T_map_body.yaw += pose_noise_(fault_rng_) * gnss::deg_to_rad(sc_.fault.pose_noise_deg);
    }
    const Pose T_map_lidar = make_pose(T_map_body) * T_base_lidar_;
    if (sc_.lidar.deskew && !fixed_T_map_body_) {
      // Ego motion over the next 50 ms, in the LiDAR frame at the stamp.
      constexpr DurationNs kDt = 50 * kNsPerMs;
      // Waits (at most wait_for_pose) for GNSS to cover that instant rather than
      // extrapolating: the result depends on the data only, so a replay of the
      // recording reproduces the live detections (and a lossless replay is deterministic).
      if (Result<Pose3D> later = poses_.wait_and_lookup(gnss_ns + kDt, sc_.gnss.wait_for_pose_ns); later) {
        const Pose T_lidar0_lidar1 = T_map_lidar.inverse() * (make_pose(*later) * T_base_lidar_);
        const double dt_s = to_seconds(kDt);
        lidar::EgoMotion m;
        m.vx_mps = T_lidar0_lidar1.translation().x() / dt_s;
        m.vy_mps = T_lidar0_lidar1.translation().y() / dt_s;
        m.vz_mps = T_lidar0_lidar1.translation().z() / dt_s;
        m.yaw_rate_radps = rpy_from_rotation(T_lidar0_lidar1.rotation()).yaw / dt_s;
        lidar::deskew(cloud, m, stamp_ns);
      }
    }
    const auto t0 = Steady::now();
    detection::DetectionResult result = detector_.detect(cloud);
    const auto took_ns = static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(Steady::now() - t0).count());
    counters_.detect_ns_total.fetch_add(took_ns);
    for (std::uint64_t m = counters_.detect_ns_max.load(); took_ns > m && !counters_.detect_ns_max.compare_exchange_weak(m, took_ns);) {
    }
    DetectionArray msg;
    msg.header.agent_id = config_.agent.id;
    msg.header.sensor_stamp_ns = stamp_ns;
    msg.header.receive_stamp_ns = job->receive_ns + sc_.fault.extra_latency_ns;
    msg.header.frame_id = config_.agent.lidar_frame_id;
    msg.header.sequence_number = sequence++;
    msg.sensor_pose = to_pose3d(T_map_lidar);
    msg.boxes = std::move(result.boxes);
    if (const Status s = output_->detections(msg, stamp_ns); s) {
      counters_.detections_published.fetch_add(1);
    } else {
      counters_.publish_failures.fetch_add(1);
      warn.warn("detections publish failed: {}", s.to_string());
    }
    // A fixed-pose agent has no GNSS stream: its EgoState follows the data time.
    if (fixed_T_map_body_ && stamp_ns >= next_fixed_ego_ns_) {
      publish_fixed_ego(stamp_ns, job->receive_ns);
      next_fixed_ego_ns_ = stamp_ns + config_.status_period_ns;
    }
  }
  poses_.consumer_done();
  detection_done_ = true;
}

void SensorAgent::camera_loop() {
  log::RateLimitedLogger warn(logger_);
  std::uint32_t sequence = 0;
  while (!camera_stop_ && !app::StopSignal::requested() && !camera_->at_end()) {
    Result<camera::CameraFrame> frame = camera_->read();
    if (!frame) continue;  // counted by the camera (end of file, a failed grab, no sensor stamp)
    Result<CompressedImage> image = camera_->compress(*frame);
    if (!image) {
      camera_failures_.fetch_add(1);
      warn.warn("camera frame {} not encoded: {}", frame->index, image.status().to_string());
      continue;
    }
    image->header.agent_id = config_.agent.id;
    image->header.sequence_number = sequence++;
    camera_frames_.fetch_add(1);
    if (recording_) recording_->check((*recording_)->add_image(*image));
    if (const Status s = output_->image(*image, image->header.sensor_stamp_ns); !s) {
      counters_.publish_failures.fetch_add(1);
      warn.warn("camera image publish failed: {}", s.to_string());
    }
  }
}

void SensorAgent::send_status() {
  const TimestampNs now_ns = wall_now_ns();
  const double window_s = std::max(1e-9, to_seconds(now_ns - previous_.at_ns));
  Snapshot now;
  now.at_ns = now_ns;
  now.rotations = counters_.rotations.load();
  now.ego = counters_.ego_published.load();
  now.can = counters_.can_frames.load();
  now.detections = counters_.detections_published.load();
  now.dropped = counters_.rotations_dropped_queue.load() + counters_.rotations_dropped_no_pose.load();
  const auto rate = [&](std::uint64_t a, std::uint64_t b) { return static_cast<float>(static_cast<double>(a - b) / window_s); };
  heartbeat_.header.sensor_stamp_ns = now_ns;
  heartbeat_.header.receive_stamp_ns = now_ns;
  ++heartbeat_.header.sequence_number;
  heartbeat_.lidar_rate_hz = rate(now.rotations, previous_.rotations);
  heartbeat_.gnss_rate_hz = rate(now.ego, previous_.ego);
  heartbeat_.can_rate_hz = rate(now.can, previous_.can);
  heartbeat_.detection_rate_hz = rate(now.detections, previous_.detections);
  heartbeat_.packets_received = counters_.lidar_packets.load();
  heartbeat_.packets_dropped = counters_.lidar_kernel_drops.load();
  heartbeat_.decode_errors = counters_.lidar_bad_packets.load() + counters_.lidar_source_errors.load() +
                            counters_.gnss_bad.load() + counters_.gnss_problems.load() + counters_.poses_rejected.load() + counters_.can_bad.load() +
                            counters_.can_rejected.load();
  heartbeat_.frames_dropped = now.dropped;
  const bool gnss_silent = gnss_source_ && !gnss_done_ && now.ego == previous_.ego;
  const bool recording_failed = recording_ && recording_->failed();
  heartbeat_.health =
      (now.dropped > previous_.dropped || gnss_silent || recording_failed) ? Health::kDegraded : Health::kOk;
  const std::uint64_t detected = std::max<std::uint64_t>(1, now.detections);
  heartbeat_.message = fmt::format("detect {:.1f} ms mean, {:.1f} ms max; dropped {} (queue {}, no pose {})",
                                  static_cast<double>(counters_.detect_ns_total.load()) / 1e6 / static_cast<double>(detected),
                                  static_cast<double>(counters_.detect_ns_max.load()) / 1e6, now.dropped,
                                  counters_.rotations_dropped_queue.load(), counters_.rotations_dropped_no_pose.load());
  if (gnss_silent) heartbeat_.message += "; no GNSS in this period";
  if (recording_failed) heartbeat_.message += "; raw sensor recording stopped";
  if (const Status s = output_->status(heartbeat_, now_ns); !s) logger_->warn("status publish failed: {}", s.to_string());
  previous_ = now;
}

void SensorAgent::publish_fixed_ego(TimestampNs sensor_ns, TimestampNs receive_ns) {
  {
    EgoState ego;
    ego.header.agent_id = config_.agent.id;
    ego.header.sequence_number = static_cast<std::uint32_t>(counters_.ego_published.load());
    ego.header.sensor_stamp_ns = sensor_ns;
    ego.header.receive_stamp_ns = receive_ns;
    ego.header.frame_id = "map";
    ego.latitude_deg = sc_.fixed_pose.position.latitude_deg;
    ego.longitude_deg = sc_.fixed_pose.position.longitude_deg;
    ego.altitude_m = sc_.fixed_pose.position.altitude_m;
    if (auto utm = geodesy::try_to_utm(sc_.fixed_pose.position); utm) {
      ego.utm_x = utm->easting_m;
      ego.utm_y = utm->northing_m;
      ego.utm_z = utm->altitude_m;
      ego.utm_zone = utm->zone;
      ego.utm_north = utm->north;
    }
    ego.roll = gnss::deg_to_rad(sc_.fixed_pose.roll_deg);
    ego.pitch = gnss::deg_to_rad(sc_.fixed_pose.pitch_deg);
    ego.yaw = gnss::deg_to_rad(sc_.fixed_pose.yaw_deg);
    ego.fix_quality = FixQuality::kRtkFixed;
    if (output_->ego_state(ego, sensor_ns)) counters_.ego_published.fetch_add(1);
  }
}

void SensorAgent::log_summary() {
  const auto& ds = decoder_.stats();
  const auto ps = poses_.stats();
  const std::uint64_t published = counters_.detections_published.load();
  logger_->info(
      "lidar: {} packets ({} rejected, {} kernel drops), {} rotations, {} detection arrays; dropped {} rotations "
      "(queue full {}, no pose {}), {} partial skipped; detection {:.1f} ms mean, {:.1f} ms max",
      counters_.lidar_packets.load(), ds.rejected_packets, counters_.lidar_kernel_drops.load(),
      counters_.rotations.load(), published,
      counters_.rotations_dropped_queue.load() + counters_.rotations_dropped_no_pose.load(),
      counters_.rotations_dropped_queue.load(), counters_.rotations_dropped_no_pose.load(),
      counters_.rotations_partial_skipped.load(),
      static_cast<double>(counters_.detect_ns_total.load()) / 1e6 / static_cast<double>(std::max<std::uint64_t>(1, published)),
      static_cast<double>(counters_.detect_ns_max.load()) / 1e6);
  logger_->info("gnss: {} samples, {} ego states, {} rejected fixes, {} decode problems, {} repeated epochs skipped, {} "
                "out-of-order fixes; poses {} buffered, {} non-finite, {} evicted; lookups {} interpolated, {} "
                "extrapolated, {} too new, {} too old, {} in gaps",
                counters_.gnss_samples.load(), counters_.ego_published.load(), counters_.gnss_bad.load(),
                counters_.gnss_problems.load(), counters_.pose_duplicates.load(),
                counters_.poses_rejected.load() + ps.out_of_order + ps.duplicates, ps.added, ps.non_finite,
                ps.evicted, ps.interpolated, ps.extrapolated, ps.too_new, ps.too_old, ps.gaps);
  if (can_bus_) {
    const auto cc = can_bus_->counters();
    logger_->info("can: {} frames, {} rejected, {} bad; {} vehicle states", counters_.can_frames.load(), cc.rejected,
                  counters_.can_bad.load(), counters_.vehicle_published.load());
  }
  if (camera_) {
    const auto& k = camera_->counters();
    logger_->info("camera: {} frames, {} images published, {} read failures, {} encode failures",
                  k.frames, camera_frames_.load(), k.read_failures, camera_failures_.load());
  }
}

}  // namespace

int run_sensor_agent(const EdgeAgentConfig& config, const fs::path& config_dir) {
  SensorAgent agent(config, config_dir, /*offline=*/false);  // opens every source first: errors before DDS
  DdsAgentOutput output(config, config_dir);
  return agent.run(output);
}

AgentRecording process_agent_offline(const EdgeAgentConfig& config, const fs::path& config_dir) {
  SensorAgent agent(config, config_dir, /*offline=*/true);
  MemoryAgentOutput output(config.agent.id);
  agent.run(output);
  AgentRecording recording = output.take();
  recording.rotations = agent.rotations();
  recording.rotations_dropped = agent.rotations_dropped();
  return recording;
}

}  // namespace cooptraj::edge
