#include "cooptraj/edge/sensor_config.hpp"

#include <map>
#include <string>

#include "cooptraj/common/csv.hpp"
#include "cooptraj/config/message_binds.hpp"
#include "cooptraj/detection/config_yaml.hpp"

namespace cooptraj::edge {

void bind(config::Node& n, LidarSection& s) {
  n.optional("input", s.input, kLidarInputNames);
  if (s.input == LidarSection::Input::kPcap || s.input == LidarSection::Input::kRosbag2) {
    n.required("path", s.path, config::kAsWritten);  // relative to source.data_dir
  } else {
    n.optional("path", s.path, config::kAsWritten);
  }
  n.optional("topic", s.topic);
  n.optional("port", s.port, config::Range{0, 65535});
  n.optional("bind_address", s.bind_address);
  n.optional("multicast_group", s.multicast_group);
  n.optional("receive_buffer_bytes", s.receive_buffer_bytes, config::Range{0, 1 << 30});
  n.optional("model", s.model, {"vlp32c", "vlp16", "hdl32e"});
  n.optional("calibration", s.calibration);
  n.optional("time_source", s.time_source, kPacketTimeSourceNames);
  n.optional("return_mode", s.return_mode, kReturnModeNames);
  n.optional("min_range_m", s.min_range_m, config::at_least(0.0));
  n.optional("max_range_m", s.max_range_m, config::greater_than(0.0));
  if (s.max_range_m <= s.min_range_m) n.fail("max_range_m", "must be above min_range_m");
  n.optional("scan_phase_deg", s.scan_phase_deg, config::Range{0.0, 360.0});
  n.optional("complete_only", s.complete_only);
  n.optional("deskew", s.deskew);
  n.optional("queue_rotations", s.queue_rotations, config::Range<std::size_t>{1, 100});
}

void bind(config::Node& n, GnssSection& s) {
  using Input = GnssSection::Input;
  n.optional("input", s.input, kGnssInputNames);
  n.optional("format", s.format, kGnssFormatNames);
  if (s.input == Input::kFile || s.input == Input::kPcap || s.input == Input::kRosbag2) {
    n.required("path", s.path, config::kAsWritten);  // relative to source.data_dir
  } else {
    n.optional("path", s.path, config::kAsWritten);
  }
  n.optional("topic", s.topic);
  n.optional("host", s.host);
  n.optional("port", s.port, config::Range{0, 65535});
  if (s.input == Input::kSerial) {
    n.required("device", s.device);
  } else {
    n.optional("device", s.device);
  }
  n.optional("baud", s.baud, config::Range{50, 4000000});
  n.optional("stamp", s.stamp, kGnssStampNames);
  n.optional("imu_rate_hz", s.imu_rate_hz, config::greater_than(0.0));
  n.optional("ins_time", s.ins.time_format, kInsTimeNames);
  n.optional("ins_heading", s.ins.heading_convention, kInsHeadingNames);
  n.optional("ins_angles", s.ins.angle_unit, kInsAngleNames);
  n.optional("ins_pitch", s.ins.pitch_convention, kInsPitchNames);
  std::map<std::string, std::string> columns;
  n.optional("ins_columns", columns);
  for (const auto& [field, header] : columns) {
    std::string* column = gnss::ins_csv_column(s.ins, field);
    if (column == nullptr) {
      n.fail("ins_columns", "unknown field '" + field + "' (fields: " + std::string(gnss::ins_csv_fields()) + ")");
    } else {
      *column = header;
    }
  }
  if (s.ins.time_format == gnss::InsCsvConfig::TimeFormat::kGpsWeekSeconds && s.ins.week.empty()) {
    n.fail("ins_columns", "ins_time gps_week needs the week column (ins_columns: {week: HEADER})");
  }
  std::string header;
  n.optional("ins_header", header);
  if (!header.empty()) {
    s.ins.header = split_csv(header, s.ins.delimiter);
    const Result<gnss::InsCsvColumns> found = gnss::InsCsvColumns::find(s.ins.header, s.ins);
    if (!found) n.fail("ins_header", found.status().message());
  }
  n.optional("buffer_samples", s.buffer_samples, config::Range<std::size_t>{2, 10'000'000});
  n.optional_duration("max_extrapolation", s.max_extrapolation_ns);
  n.optional_duration("max_gap", s.max_gap_ns);
  n.optional_duration("wait_for_pose", s.wait_for_pose_ns);
  if (s.max_extrapolation_ns < 0) n.fail("max_extrapolation", "must not be negative");
  if (s.max_gap_ns <= 0) n.fail("max_gap", "must be positive");
  if (s.wait_for_pose_ns < 0) n.fail("wait_for_pose", "must not be negative");
}

gnss::StreamFormat stream_format(GnssSection::Format format) noexcept {
  switch (format) {
    case GnssSection::Format::kNovatel: return gnss::StreamFormat::kNovatel;
    case GnssSection::Format::kNmea: return gnss::StreamFormat::kNmea;
    case GnssSection::Format::kInsCsv: return gnss::StreamFormat::kInsCsv;
    case GnssSection::Format::kAuto: break;
  }
  return gnss::StreamFormat::kAuto;
}

void bind(config::Node& n, FixedPoseSection& s) {
  s.enabled = true;
  n.required("latitude_deg", s.position.latitude_deg, config::Range{-90.0, 90.0});
  n.required("longitude_deg", s.position.longitude_deg, config::Range{-180.0, 180.0});
  n.required("altitude_m", s.position.altitude_m);
  n.optional("roll_deg", s.roll_deg, config::Range{-180.0, 180.0});
  n.optional("pitch_deg", s.pitch_deg, config::Range{-90.0, 90.0});
  n.optional("yaw_deg", s.yaw_deg, config::Range{-360.0, 360.0});
}

void bind(config::Node& n, CanSection& s) {
  n.optional("input", s.input, kCanInputNames);
  if (s.input == CanSection::Input::kLog || s.input == CanSection::Input::kRosbag2) {
    n.required("path", s.path, config::kAsWritten);  // relative to source.data_dir
  } else {
    n.optional("path", s.path, config::kAsWritten);
  }
  n.optional("topic", s.topic);
  n.optional("interface", s.interface);
  n.optional("port", s.port, config::Range{1, 65535});
  n.optional("bind_address", s.bind_address);
  n.optional("multicast_group", s.multicast_group);
  if (s.input != CanSection::Input::kNone) {
    n.required("dbc", s.dbc);
    n.required("mapping", s.mapping);
  } else {
    n.optional("dbc", s.dbc);
    n.optional("mapping", s.mapping);
  }
  n.optional("mapping_section", s.mapping_section);
  n.optional("stamp", s.stamp, kStampSourceNames);
  n.optional_duration("publish_period", s.publish_period_ns);
  if (s.publish_period_ns < 0) n.fail("publish_period", "must not be negative");
}

void bind(config::Node& n, TopicsSection& s) {
  n.optional("detections", s.detections);
  n.optional("ego_state", s.ego_state);
  n.optional("vehicle_state", s.vehicle_state);
  n.optional("agent_status", s.agent_status);
  n.optional("camera_image", s.camera_image);
}

void bind(config::Node& n, QosSection& s) {
  const config::Choices profiles(kQosProfileNames);
  n.optional("detections", s.detections, profiles);
  n.optional("ego_state", s.ego_state, profiles);
  n.optional("vehicle_state", s.vehicle_state, profiles);
  n.optional("agent_status", s.agent_status, profiles);
  n.optional("camera_image", s.camera_image, profiles);
}

void bind(config::Node& n, RecordSection& s) {
  n.optional("directory", s.directory);
  n.optional("topic_prefix", s.topic_prefix);
  double size_mib = static_cast<double>(s.max_bag_size_bytes) / (1024.0 * 1024.0);
  n.optional("max_bag_size_mib", size_mib, config::at_least(0.0));
  s.max_bag_size_bytes = static_cast<std::uint64_t>(size_mib * 1024.0 * 1024.0);
  n.optional_duration("max_bag_duration", s.max_bag_duration_ns);
  n.optional_duration("commit_interval", s.commit_interval_ns);
  if (s.max_bag_duration_ns < 0) n.fail("max_bag_duration", "must not be negative");
  if (s.commit_interval_ns <= 0) n.fail("commit_interval", "must be positive");
}

void bind(config::Node& n, FaultSection& s) {
  n.optional("pose_noise_m", s.pose_noise_m, config::Range{0.0, 100.0});
  n.optional("pose_noise_deg", s.pose_noise_deg, config::Range{0.0, 180.0});
  n.optional_duration("extra_latency", s.extra_latency_ns);
  if (s.extra_latency_ns < 0) n.fail("extra_latency", "must not be negative");
  n.optional("seed", s.seed);
}

void bind_sensor_sections(config::Node& n, SensorConfig& c) {
  n.optional("lidar", c.lidar);
  n.optional("gnss", c.gnss);
  if (n.has("fixed_pose")) n.optional("fixed_pose", c.fixed_pose);
  n.optional("can", c.can);
  n.optional("detection", c.detection);  // its detector keys are checked where they are bound
  n.optional("topics", c.topics);
  n.optional("qos", c.qos);
  n.optional("record", c.record);
  n.optional("fault", c.fault);
  c.camera_enabled = n.has("camera");
  if (c.camera_enabled) n.optional("camera", c.camera);
  n.optional_duration("clock_offset", c.clock_offset_ns);
  if (c.gnss.input == GnssSection::Input::kNone && !c.fixed_pose.enabled) {
    n.fail("fixed_pose", "gnss.input is none: a fixed_pose (surveyed pose of the agent) is required");
  }
}

}  // namespace cooptraj::edge
