// `edge_agent detect --input FILE --out FILE.csv [--config FILE]` (or --out DIR/
// with cloud files: one CSV per file): the LiDAR
// detection pipeline (cooptraj::detection) offline, one CSV row per box:
//   frame,time,x,y,z,length,width,height,yaw,score,label,points
// in the LiDAR frame (time [s since the Unix epoch], lengths [m], yaw [rad],
// z of the box centre, label = car | truck | pedestrian | cyclist | unknown).

#include "cmd_detect.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/app/app.hpp"
#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/detection/config_yaml.hpp"
#include "cooptraj/detection/detector.hpp"
#include "cooptraj/edge/detection_stage.hpp"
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

constexpr std::size_t kVelodyneDataPacketBytes = 1206;

struct DetectOptions {
  std::string input;
  std::string out;
  std::string config_file;
  std::string config_section;
  std::optional<DetectionStageConfig::Backend> backend;  ///< unset: the config's
  std::string cnn_model;      ///< cnn_seg model file (.onnx / .caffemodel / .prototxt)
  std::string cnn_prototxt;   ///< Caffe .prototxt for a .caffemodel
  lidar::PacketTimeSource time_source = lidar::PacketTimeSource::kReceipt;
  std::string model = "auto";
  std::string calibration;
  std::string topic;
  int port = 0;
  double scan_phase_deg = 0.0;
  std::size_t max_frames = 0;  // 0 = all
};

/// Writes the CSV and keeps the totals.
class BoxWriter {
 public:
  explicit BoxWriter(const std::string& path) : path_(path), out_(path) {
    if (!out_) throw IoError(path + ": cannot open for writing");
    out_ << "frame,time,x,y,z,length,width,height,yaw,score,label,points\n";
  }
  void write(std::size_t frame, TimestampNs stamp_ns, const detection::DetectionResult& r) {
    char line[320];
    const auto sec = stamp_ns / kNsPerSecond;
    const auto frac = stamp_ns % kNsPerSecond;
    for (const auto& b : r.boxes) {
      std::snprintf(line, sizeof(line), "%zu,%lld.%09lld,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.4f,%.3f,%s,%u\n", frame,
                    static_cast<long long>(sec), static_cast<long long>(frac), b.center_x, b.center_y, b.center_z,
                    b.length, b.width, b.height, b.yaw, static_cast<double>(b.score), to_string(b.class_label),
                    b.point_count);
      out_ << line;
    }
    if (!out_) throw IoError(path_ + ": write failed");
    ++frames_;
    boxes_ += r.boxes.size();
  }
  void close() {
    out_.close();
    if (!out_) throw IoError(path_ + ": write failed");
  }
  [[nodiscard]] std::size_t frames() const { return frames_; }
  [[nodiscard]] std::size_t boxes() const { return boxes_; }

 private:
  std::string path_;
  std::ofstream out_;
  std::size_t frames_ = 0;
  std::size_t boxes_ = 0;
};

/// Runs the detector on each cloud the input yields, until max_frames.
class FrameSink {
 public:
  FrameSink(const DetectOptions& o, DetectionStage& detector, BoxWriter& writer)
      : o_(o), detector_(detector), writer_(writer) {}
  /// False once max_frames is reached.
  bool operator()(const lidar::PointCloud& cloud) {
    if (o_.max_frames > 0 && writer_.frames() >= o_.max_frames) return false;
    writer_.write(writer_.frames(), cloud.stamp_ns, detector_.detect(cloud));
    return o_.max_frames == 0 || writer_.frames() < o_.max_frames;
  }

 private:
  const DetectOptions& o_;
  DetectionStage& detector_;
  BoxWriter& writer_;
};

std::optional<lidar::VelodyneModel> model_of_product(std::uint8_t product) {
  for (const auto m : {lidar::VelodyneModel::kVlp16, lidar::VelodyneModel::kVlp32c, lidar::VelodyneModel::kHdl32e}) {
    if (lidar::product_id(m) == product) return m;
  }
  return std::nullopt;
}

/// The model named by --model, or the one the first data packet's product id names.
lidar::VelodyneModel resolve_model(const DetectOptions& o, const std::function<std::unique_ptr<lidar_io::PacketSource>()>& open) {
  if (o.model != "auto") {
    const auto m = lidar::parse_model(o.model);
    if (!m) throw ConfigError("--model: unknown model '" + o.model + "'");
    return *m;
  }
  auto source = open();
  for (std::size_t n = 0; n < 10000 && !source->finished(); ++n) {
    auto p = source->next();
    if (!p || p->bytes.size() != kVelodyneDataPacketBytes) continue;
    if (const auto m = model_of_product(p->bytes[1205])) return *m;
  }
  throw ConfigError(o.input + ": cannot tell the sensor model from the packets (no known product id); pass --model");
}

void detect_packets(const DetectOptions& o, const std::function<std::unique_ptr<lidar_io::PacketSource>()>& open,
                    FrameSink& sink) {
  const lidar::VelodyneModel model = resolve_model(o, open);
  lidar::DecoderConfig dc;
  dc.model = model;
  dc.azimuth_interpolation = lidar::AzimuthInterpolation::kNebulaCompatible;
  dc.time_source = o.time_source;
  lidar::Calibration calibration = o.calibration.empty() ? lidar::default_calibration(model)
                                                         : lidar_io::load_calibration_file(o.calibration, model);
  lidar::VelodyneDecoder decoder(dc, std::move(calibration));
  lidar::AssemblerConfig ac;
  ac.cut_angle_deg = o.scan_phase_deg;
  ac.cut_on_packet_boundary = true;
  lidar::RotationAssembler assembler(ac);
  auto source = open();
  log::RateLimitedLogger warn(log::get("detect"));
  std::vector<lidar::LidarPoint> points;
  std::vector<lidar::Rotation> done;
  bool more = true;
  while (more && !source->finished()) {
    auto packet = source->next();
    if (!packet) continue;
    points.clear();
    const Status s = decoder.decode(packet->bytes, packet->stamp_ns, points);
    if (!s) warn.warn("{}: packet at {} ns rejected: {}", source->describe(), packet->stamp_ns, s.to_string());
    assembler.add(points, done);
    for (const auto& r : done) {
      if (more) more = sink(r.cloud);
    }
    done.clear();
  }
  if (auto last = assembler.flush(); last && more) (void)sink(last->cloud);
  const auto& ds = decoder.stats();
  std::cout << "decoded: " << lidar::to_string(model) << ", " << ds.data_packets << " data packets, " << ds.points
            << " points, " << assembler.stats().rotations << " rotations\n";
  if (ds.data_packets == 0) throw IoError(o.input + ": no Velodyne data packet decoded");
}

bool is_cloud_file(const std::filesystem::path& p) {
  const auto ext = p.extension().string();
  return ext == ".pcd" || ext == ".bin";
}

/// The .pcd / .bin files of a folder, sorted by name; IoError when there is none.
std::vector<std::filesystem::path> cloud_files_in(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(folder)) {
    if (e.is_regular_file() && is_cloud_file(e.path())) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw IoError(folder.string() + ": folder holds no .pcd or .bin file and is not a rosbag2 bag");
  return files;
}

lidar::PointCloud read_cloud_file(const std::filesystem::path& p) {
  return p.extension() == ".pcd" ? lidar_io::read_pcd_file(p) : lidar_io::read_kitti_bin_file(p);
}

void print_counters(const detection::DetectionCounters& c) {
  std::cout << "points: " << c.points_in << " in, " << c.points_non_finite << " non-finite, " << c.points_outside_roi
            << " outside ROI, " << c.points_self_vehicle << " self vehicle, " << c.points_ground << " ground, "
            << c.points_above_objects << " above objects, " << c.points_obstacle << " obstacle\n"
            << "clusters: " << c.clusters << " found, " << c.clusters_too_few_points << " too few points, "
            << c.clusters_too_many_points << " too many points, " << c.clusters_oversized << " oversized, "
            << c.clusters_split_at_seam << " split at the rotation seam, " << c.clusters_split
            << " too large for one object and split, " << c.clusters_split_side_by_side
            << " people side by side cut in two\n"
            << "boxes: " << c.boxes << " written, " << c.boxes_low_score << " low score, " << c.boxes_unknown_dropped
            << " unknown dropped, " << c.boxes_overlap_suppressed << " inside a larger box, " << c.boxes_seam_twins
            << " seam twins, " << c.boxes_split_fragments
            << " pieces of split clusters dropped (too short for a car, or truck-sized)\n";
}

int run_detect(const DetectOptions& o) {
  DetectionStageConfig config;
  if (!o.config_file.empty()) {
    config = config::load_file<DetectionStageConfig>(o.config_file, o.config_section);
  }
  if (o.backend) config.backend = *o.backend;
  if (!o.cnn_model.empty()) config.cnn.model.model_path = o.cnn_model;
  if (!o.cnn_prototxt.empty()) config.cnn.model.config_path = o.cnn_prototxt;
  if (config.backend == DetectionStageConfig::Backend::kCnnSeg && config.cnn.model.model_path.empty()) {
    throw ConfigError("--backend cnn_seg needs --cnn-model FILE (CoopTraj ships no weights: bring your own)");
  }
  DetectionStage detector(config);  // validates: ConfigError on a bad value, IoError naming a missing model
  const std::filesystem::path input(o.input);
  std::error_code ec;
  if (!std::filesystem::exists(input, ec)) throw IoError(o.input + ": no such file or directory");
  // --out DIR (an existing folder, or a path ending in '/'): one CSV per cloud
  // file, named after it (the layout of KITTI's label_2 and `detect-eval --kitti`).
  const bool out_is_folder = std::filesystem::is_directory(o.out, ec) || o.out.ends_with('/');
  const bool input_is_folder = std::filesystem::is_directory(input, ec) && !lidar_io::is_rosbag2(input);
  if (out_is_folder) {
    if (!input_is_folder && !is_cloud_file(input)) {
      throw ConfigError("--out " + o.out + " is a folder: that needs --input as a .pcd / .bin file or a folder of them");
    }
    app::make_output_folder(o.out, "--out");
    const auto files = input_is_folder ? cloud_files_in(input) : std::vector<std::filesystem::path>{input};
    std::size_t frames = 0, boxes = 0, skipped = 0;
    for (const auto& f : files) {
      if (o.max_frames > 0 && frames >= o.max_frames) break;
      lidar::PointCloud cloud;
      try {
        cloud = read_cloud_file(f);
      } catch (const IoError& e) {  // a bad frame is skipped (no CSV: an evaluation names it missing)
        std::cerr << "skipped: " << e.what() << "\n";
        ++skipped;
        continue;
      }
      BoxWriter writer((std::filesystem::path(o.out) / (f.stem().string() + ".csv")).string());
      writer.write(0, cloud.stamp_ns, detector.detect(cloud));
      writer.close();
      ++frames;
      boxes += writer.boxes();
    }
    print_counters(detector.totals());
    std::cout << "wrote: " << boxes << " boxes of " << frames << " frames to " << o.out << " (one CSV per frame)";
    if (skipped > 0) std::cout << "; " << skipped << " unreadable files skipped";
    std::cout << "\n";
    return exit_code::kOk;
  }

  BoxWriter writer(o.out);
  FrameSink sink(o, detector, writer);

  if (lidar_io::is_rosbag2(input)) {
    detect_packets(o, [&] { return std::make_unique<lidar_io::Rosbag2PacketSource>(input, o.topic); }, sink);
  } else if (input_is_folder) {
    for (const auto& f : cloud_files_in(input)) {
      if (!sink(read_cloud_file(f))) break;
    }
  } else if (is_cloud_file(input)) {
    (void)sink(read_cloud_file(input));
  } else if (lidar_io::is_rosbag1(input)) {
    lidar_io::Rosbag1PointCloudReader reader(input, o.topic);
    if (reader.size() == 0) throw IoError(o.input + ": ROS 1 bag holds no sensor_msgs/PointCloud2 message");
    while (auto c = reader.next()) {
      if (!sink(c->cloud)) break;
    }
  } else {
    lidar_io::PcapSourceConfig pc;
    pc.port = static_cast<std::uint16_t>(o.port);
    detect_packets(o, [&] { return std::make_unique<lidar_io::PcapPacketSource>(input, pc); }, sink);
  }
  writer.close();
  print_counters(detector.totals());
  std::cout << "wrote: " << writer.boxes() << " boxes of " << writer.frames() << " frames to " << o.out << "\n";
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_detect_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "detect", "detect objects (3D boxes) in a LiDAR recording: pcap/pcapng, rosbag2 VelodyneScan, ROS 1 "
                "PointCloud2 bag, PCD or KITTI .bin (one frame) or a folder of PCD/.bin; one CSV row per box");
  auto o = std::make_shared<DetectOptions>();
  cmd->add_option("--input", o->input, "recording: pcap / pcapng, rosbag2 folder or .db3, ROS 1 .bag, .pcd, .bin, or a folder")
      ->required();
  cmd->add_option("--out", o->out,
                  "CSV to write: frame,time,x,y,z,length,width,height,yaw,score,label,points; a folder (existing, or "
                  "ending in /) with cloud files as input: one NAME.csv per NAME.pcd / NAME.bin")
      ->required();
  cmd->add_option("--config", o->config_file,
                  "detector settings YAML (keys: backend, cnn_seg, roi, ground, cluster, box, ...)");
  cmd->add_option("--config-section", o->config_section, "dotted key of the detector settings in --config (default: the root)");
  cmd->add_option("--model", o->model, "packets: sensor model (auto: from the packets' product id)")
      ->check(CLI::IsMember({"auto", "vlp32c", "vlp16", "hdl32e"}))->capture_default_str();
  cmd->add_option("--calibration", o->calibration, "packets: calibration YAML (default: built-in tables)");
  cmd->add_option("--topic", o->topic, "bags: topic (default: every VelodyneScan / PointCloud2 topic)");
  cmd->add_option("--port", o->port, "pcap: keep UDP datagrams of this port only (0 = any)")->check(CLI::Range(0, 65535));
  cmd->add_option("--scan-phase", o->scan_phase_deg, "packets: azimuth where a rotation is cut [deg]")
      ->check(app::finite_number(0.0, 360.0))->capture_default_str();
  cmd->add_option("--max-frames", o->max_frames, "stop after this many frames (0 = all)")->capture_default_str()
      ->check(app::integer_in(0, 1000000000));
  // The spellings of the agent config's detection.backend and lidar.time_source.
  app::add_enum_option(*cmd, "--backend", o->backend, kDetectionBackendNames,
                       "segmentation: geometric (default) or cnn_seg (needs --cnn-model)");
  cmd->add_option("--cnn-model", o->cnn_model, "cnn_seg: your model (.onnx, or Caffe .caffemodel with --cnn-prototxt)");
  cmd->add_option("--cnn-prototxt", o->cnn_prototxt, "cnn_seg: the Caffe deploy .prototxt of --cnn-model");
  app::add_enum_option(*cmd, "--time-source", o->time_source, kPacketTimeSourceNames,
                       "packets: frame time from receipt (capture stamps) or sensor (us past the hour)");
  return [o]() -> int { return run_detect(*o); };
}

}  // namespace cooptraj::edge
