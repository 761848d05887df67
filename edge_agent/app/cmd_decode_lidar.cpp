// `edge_agent decode-lidar --input FILE --model vlp32c|vlp16|hdl32e ... --out DIR`:
// decodes Velodyne packets into one PCD per rotation (DIR/000000.pcd, ...).

#include "cmd_decode_lidar.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "cooptraj/app/app.hpp"
#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/edge/sensor_config.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/lidar_io/pcap_packet_source.hpp"
#include "cooptraj/lidar_io/rosbag1_pointcloud.hpp"
#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::edge {
namespace {

struct DecodeLidarOptions {
  std::string input;
  std::string model;
  std::string calibration;
  lidar::ReturnSelection return_mode = lidar::ReturnSelection::kStrongest;
  double min_range_m = 0.4;
  double max_range_m = 200.0;
  double cloud_min_angle_deg = 0.0;
  double cloud_max_angle_deg = 360.0;
  double scan_phase_deg = 0.0;
  std::string out_dir;
  std::string pcd_format = "binary";
  bool nebula_compatible = true;  // the reference driver's conventions (see --manual-timing)
  lidar::PacketTimeSource time_source = lidar::PacketTimeSource::kReceipt;
  int port = 0;
  std::string topic;
  bool complete_only = false;
  bool real_time = false;
};

std::string pcd_name(std::size_t index) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06zu.pcd", index);
  return name;
}

class CloudWriter {
 public:
  CloudWriter(std::filesystem::path dir, lidar::PcdEncoding encoding) : dir_(std::move(dir)), encoding_(encoding) {}
  void write(const lidar::PointCloud& cloud) { lidar_io::write_pcd_file(dir_ / pcd_name(count_++), cloud, encoding_); }
  [[nodiscard]] std::size_t count() const { return count_; }

 private:
  std::filesystem::path dir_;
  lidar::PcdEncoding encoding_;
  std::size_t count_ = 0;
};

int decode_ros1(const DecodeLidarOptions& o, CloudWriter& writer) {
  lidar_io::Rosbag1PointCloudReader reader(o.input, o.topic);
  if (reader.size() == 0) throw IoError(o.input + ": ROS 1 bag holds no sensor_msgs/PointCloud2 message");
  while (auto c = reader.next()) writer.write(c->cloud);
  const auto& s = reader.stats();
  std::cout << "read: " << s.messages + s.bad_messages << " PointCloud2 messages (ROS 1 bag " << o.input << ")\n"
            << "decoded: " << s.messages << " clouds, " << s.points << " points\n"
            << "rejected: " << s.bad_messages << " messages\n"
            << "wrote: " << writer.count() << " PCD files to " << o.out_dir << "\n";
  return exit_code::kOk;
}

int decode_packets(const DecodeLidarOptions& o, lidar::VelodyneModel model, lidar_io::PacketSource& source,
                   CloudWriter& writer) {
  lidar::DecoderConfig dc;
  dc.model = model;
  dc.return_selection = o.return_mode;
  dc.azimuth_interpolation = o.nebula_compatible ? lidar::AzimuthInterpolation::kNebulaCompatible
                                                 : lidar::AzimuthInterpolation::kFiringTime;
  dc.time_source = o.time_source;
  dc.min_range_m = o.min_range_m;
  dc.max_range_m = o.max_range_m;
  dc.cloud_min_angle_deg = o.cloud_min_angle_deg;
  dc.cloud_max_angle_deg = o.cloud_max_angle_deg;
  lidar::Calibration calibration = o.calibration.empty() ? lidar::default_calibration(model)
                                                         : lidar_io::load_calibration_file(o.calibration, model);
  lidar::VelodyneDecoder decoder(dc, std::move(calibration));
  lidar::AssemblerConfig ac;
  ac.cut_angle_deg = o.scan_phase_deg;
  ac.cut_on_packet_boundary = o.nebula_compatible;
  lidar::RotationAssembler assembler(ac);

  log::RateLimitedLogger warn(log::get("decode-lidar"));
  std::vector<lidar::LidarPoint> points;
  std::vector<lidar::Rotation> done;
  std::size_t skipped_partial = 0;
  auto flush_done = [&]() {
    for (const auto& r : done) {
      if (o.complete_only && !r.complete) {
        ++skipped_partial;
        continue;
      }
      writer.write(r.cloud);
    }
    done.clear();
  };
  while (!source.finished()) {
    auto packet = source.next();
    if (!packet) continue;
    points.clear();
    const Status s = decoder.decode(packet->bytes, packet->stamp_ns, points);
    if (!s) warn.warn("{}: packet at {} ns rejected: {}", source.describe(), packet->stamp_ns, s.to_string());
    assembler.add(points, done);
    flush_done();
  }
  if (auto last = assembler.flush()) done.push_back(std::move(*last));
  flush_done();

  const auto ss = source.stats();
  const auto& ds = decoder.stats();
  const auto& as = assembler.stats();
  std::cout << "read: " << ss.packets << " packets, " << ss.bytes << " bytes (" << source.describe() << "); skipped "
            << ss.skipped << ", truncated " << ss.truncated << ", source errors " << ss.errors << ", clock jumps "
            << ss.clock_jumps << ", damaged records " << ss.damaged_records << " (" << ss.skipped_bytes
            << " bytes skipped)\n"
            << "decoded: " << ds.data_packets << " data packets, " << ds.position_packets << " position packets, "
            << ds.points << " points, " << as.rotations << " rotations (" << as.complete << " complete)\n"
            << "rejected: " << ds.rejected_packets << " packets, " << ds.invalid_blocks << " invalid blocks; "
            << "points dropped: " << ds.no_return << " no return, " << ds.out_of_range << " out of range, "
            << ds.outside_sector << " outside cloud angles, " << ds.dual_duplicates << " dual duplicates\n"
            << "warnings: " << ds.product_id_mismatch << " product id mismatch, " << ds.return_mode_mismatch
            << " return mode mismatch, " << ds.unknown_return_mode << " unknown return mode, " << ds.bad_timestamp
            << " bad timestamps, " << as.time_gaps << " time gaps, " << as.clock_jumps << " clock jumps\n"
            << "wrote: " << writer.count() << " PCD files to " << o.out_dir
            << (skipped_partial > 0 ? " (" + std::to_string(skipped_partial) + " partial rotations skipped)" : "") << "\n";
  if (ds.data_packets == 0) {
    throw IoError(o.input + ": no Velodyne data packet decoded (" + std::to_string(ss.packets) + " packets read)");
  }
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_decode_lidar_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "decode-lidar", "decode Velodyne packets (pcap/pcapng, rosbag2 VelodyneScan) or a ROS 1 PointCloud2 bag "
                      "into one PCD per rotation");
  auto o = std::make_shared<DecodeLidarOptions>();
  cmd->add_option("--input", o->input, "pcap / pcapng file, rosbag2 directory or .db3, or ROS 1 .bag")->required();
  cmd->add_option("--model", o->model, "sensor model")->required()->check(CLI::IsMember({"vlp32c", "vlp16", "hdl32e"}));
  cmd->add_option("--calibration", o->calibration, "calibration YAML (default: built-in published tables)");
  // The spellings of the agent config's lidar.return_mode and lidar.time_source (sensor_config.hpp).
  app::add_enum_option(*cmd, "--return", o->return_mode, kReturnModeNames, "echo to keep");
  cmd->add_option("--min-range", o->min_range_m, "drop points at or below this range [m]")->capture_default_str()
      ->check(app::finite_number(0.0, 1e4));
  cmd->add_option("--max-range", o->max_range_m, "drop points at or beyond this range [m]")->capture_default_str()
      ->check(app::finite_above(0.0, 1e4));
  cmd->add_option("--cloud-min-angle", o->cloud_min_angle_deg, "start of the kept sector of firing azimuths [deg]")
      ->check(app::finite_number(0.0, 360.0))->capture_default_str();
  cmd->add_option("--cloud-max-angle", o->cloud_max_angle_deg, "end of the kept sector (min > max wraps through 0) [deg]")
      ->check(app::finite_number(0.0, 360.0))->capture_default_str();
  cmd->add_option("--scan-phase", o->scan_phase_deg, "azimuth where a rotation is cut [deg]")
      ->check(app::finite_number(0.0, 360.0))->capture_default_str();
  cmd->add_option("--out", o->out_dir, "output directory (created)")->required();
  cmd->add_option("--pcd-format", o->pcd_format, "PCD encoding")->check(CLI::IsMember({"ascii", "binary"}))->capture_default_str();
  cmd->add_flag("--nebula-compatible,!--manual-timing", o->nebula_compatible,
                "default: reproduce tier4/nebula (its VLP-32C azimuth interpolation, rotation cuts between packets); "
                "--manual-timing: the user manuals' paired firing timing and exact cuts between firings");
  app::add_enum_option(*cmd, "--time-source", o->time_source, kPacketTimeSourceNames,
                       "packet time base: receipt (capture / bag stamp) or sensor (us past the hour; GNSS-synchronised sensors)");
  cmd->add_option("--port", o->port, "pcap: keep UDP datagrams of this port only (0 = any)")->check(CLI::Range(0, 65535));
  cmd->add_option("--topic", o->topic, "bag topic (default: every VelodyneScan / PointCloud2 topic)");
  cmd->add_flag("--complete-only", o->complete_only, "write only rotations that start and end at the scan phase");
  cmd->add_flag("--real-time", o->real_time, "pcap: replay at the recorded rate instead of as fast as possible");
  return [o]() -> int {
    const auto model = lidar::parse_model(o->model);
    if (!model) throw ConfigError("--model: unknown model '" + o->model + "'");
    if (!(o->min_range_m >= 0.0 && o->max_range_m > o->min_range_m)) {
      throw ConfigError("--min-range / --max-range: need 0 <= min < max");
    }
    const std::filesystem::path input(o->input);
    std::error_code ec;
    if (!std::filesystem::exists(input, ec)) throw IoError(o->input + ": no such file or directory");
    app::make_output_folder(o->out_dir, "--out");
    CloudWriter writer(o->out_dir, o->pcd_format == "ascii" ? lidar::PcdEncoding::kAscii : lidar::PcdEncoding::kBinary);
    if (lidar_io::is_rosbag2(input)) {
      lidar_io::Rosbag2PacketSource source(input, o->topic);
      return decode_packets(*o, *model, source, writer);
    }
    if (std::filesystem::is_regular_file(input, ec) && lidar_io::is_rosbag1(input)) return decode_ros1(*o, writer);
    if (!std::filesystem::is_regular_file(input, ec)) {
      throw IoError(o->input + ": not a pcap/pcapng file, rosbag2 bag or ROS 1 bag");
    }
    lidar_io::PcapSourceConfig pc;
    pc.port = static_cast<std::uint16_t>(o->port);
    pc.real_time = o->real_time;
    lidar_io::PcapPacketSource source(input, pc);
    return decode_packets(*o, *model, source, writer);
  };
}

}  // namespace cooptraj::edge
