#pragma once
/// @file sensor_config.hpp
/// Configuration of the edge agent's sensor path (`source.kind: sensors`):
/// LiDAR, GNSS/INS, CAN, a fixed surveyed pose (RSU), the detector, topics and
/// QoS, with their YAML bindings (deploy/config/edge_agent.yaml documents every
/// key). Paths stay as written; the app resolves them (recordings against
/// `source.data_dir`, DBC / mapping files against the config file).

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "cooptraj/camera/camera.hpp"
#include "cooptraj/common/stamp_source.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/edge/detection_stage.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/gnss/ego_state.hpp"
#include "cooptraj/gnss/ins_csv.hpp"
#include "cooptraj/gnss/stream_decoder.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"

namespace cooptraj::edge {

/// The LiDAR input (`lidar:`).
struct LidarSection {
  /// Where packets come from (spellings: kLidarInputNames).
  enum class Input : std::uint8_t {
    kPcap,     ///< pcap / pcapng recording
    kUdp,      ///< live sensor
    kRosbag2,  ///< velodyne_msgs/VelodyneScan, e.g. an agent's raw recording
  };
  Input input = Input::kPcap;        ///< pcap | udp | rosbag2
  std::filesystem::path path;        ///< pcap / rosbag2: recording, relative to source.data_dir
  std::string topic;                 ///< rosbag2: topic; empty = every VelodyneScan topic
  int port = 0;                      ///< pcap: keep this UDP port only (0 = any); udp: port to bind (0 = 2368)
  std::string bind_address = "0.0.0.0";  ///< udp
  std::string multicast_group;       ///< udp: join this group when non-empty
  int receive_buffer_bytes = 8 * 1024 * 1024;  ///< udp SO_RCVBUF request [bytes]
  std::string model = "vlp32c";      ///< vlp32c | vlp16 | hdl32e
  std::filesystem::path calibration; ///< calibration YAML (relative to the config file); empty = built-in
  /// sensor (us past the hour, GNSS-synchronised) | receipt (kPacketTimeSourceNames)
  lidar::PacketTimeSource time_source = lidar::PacketTimeSource::kSensorTopOfHour;
  lidar::ReturnSelection return_mode = lidar::ReturnSelection::kStrongest;  ///< strongest | last | dual (kReturnModeNames)
  double min_range_m = 0.4;          ///< [m]
  double max_range_m = 200.0;        ///< [m]
  double scan_phase_deg = 0.0;       ///< azimuth where a rotation is cut [deg]
  bool complete_only = false;        ///< drop rotations that did not start and end at the cut (e.g. the first)
  bool deskew = false;               ///< motion-correct each rotation to its stamp with the pose buffer's motion
  std::size_t queue_rotations = 2;   ///< rotations waiting for detection; more are dropped (oldest first)
};
void bind(config::Node& node, LidarSection& section);

/// The spellings of `lidar.input`.
inline constexpr std::array<config::EnumName<LidarSection::Input>, 3> kLidarInputNames{{
    {"pcap", LidarSection::Input::kPcap},
    {"udp", LidarSection::Input::kUdp},
    {"rosbag2", LidarSection::Input::kRosbag2},
}};
/// The spellings of `lidar.time_source` and of decode-lidar's / detect's --time-source.
inline constexpr std::array<config::EnumName<lidar::PacketTimeSource>, 2> kPacketTimeSourceNames{{
    {"sensor", lidar::PacketTimeSource::kSensorTopOfHour},
    {"receipt", lidar::PacketTimeSource::kReceipt},
}};
/// The spellings of `lidar.return_mode` and of decode-lidar's --return.
inline constexpr std::array<config::EnumName<lidar::ReturnSelection>, 3> kReturnModeNames{{
    {"strongest", lidar::ReturnSelection::kStrongest},
    {"last", lidar::ReturnSelection::kLast},
    {"dual", lidar::ReturnSelection::kDual},
}};

/// The GNSS/INS input (`gnss:`).
struct GnssSection {
  /// Where the bytes come from (spellings: kGnssInputNames).
  enum class Input : std::uint8_t { kFile, kPcap, kRosbag2, kUdp, kTcp, kSerial, kNone };
  /// What they are (spellings: kGnssFormatNames).
  enum class Format : std::uint8_t {
    kAuto,     ///< NovAtel and NMEA byte streams, told apart per message
    kNovatel,
    kNmea,
    kInsCsv,   ///< an INS CSV: a table (file, rosbag2) or rows streamed line by line
  };
  Input input = Input::kFile;        ///< file | pcap | rosbag2 | udp | tcp | serial | none (fixed pose)
  Format format = Format::kAuto;     ///< auto | novatel | nmea | ins_csv
  std::filesystem::path path;        ///< file / pcap / rosbag2: relative to source.data_dir
  std::string topic;                 ///< rosbag2: cooptraj_msgs/RawBytes topic; empty = the only one
  std::string host = "127.0.0.1";    ///< tcp
  int port = 0;                      ///< pcap: filter (0 = any); udp: bind port; tcp: server port
  std::string device;                ///< serial: e.g. /dev/ttyUSB0
  int baud = 115200;                 ///< serial
  gnss::StampSource stamp = gnss::StampSource::kSensor;  ///< sensor | receive: which time stamps an ego state
  double imu_rate_hz = 100.0;        ///< NovAtel CORRIMUDATA rate [Hz]
  /// format ins_csv: the table's conventions (keys ins_time, ins_angles, ins_heading, ins_pitch,
  /// spelled as kInsTimeNames ... kInsPitchNames), column names (ins_columns: FIELD: HEADER) and
  /// the header line of data without one (ins_header: "Time,Lat,...", for a stream joined late).
  gnss::InsCsvConfig ins;
  std::size_t buffer_samples = 6000; ///< pose buffer capacity [samples] (60 s at 100 Hz)
  DurationNs max_extrapolation_ns = 100 * kNsPerMs;  ///< pose lookups this far past the data [ns]
  DurationNs max_gap_ns = kNsPerSecond;  ///< no interpolation across a larger gap [ns]
  DurationNs wait_for_pose_ns = 300 * kNsPerMs;  ///< a rotation waits this long for GNSS to cover it [ns]
};
void bind(config::Node& node, GnssSection& section);

/// The spellings of `gnss.input`.
inline constexpr std::array<config::EnumName<GnssSection::Input>, 7> kGnssInputNames{{
    {"file", GnssSection::Input::kFile},
    {"pcap", GnssSection::Input::kPcap},
    {"rosbag2", GnssSection::Input::kRosbag2},
    {"udp", GnssSection::Input::kUdp},
    {"tcp", GnssSection::Input::kTcp},
    {"serial", GnssSection::Input::kSerial},
    {"none", GnssSection::Input::kNone},
}};
/// The spellings of `gnss.format` and of decode-gnss's --format (which also takes ins-csv).
inline constexpr std::array<config::EnumName<GnssSection::Format>, 4> kGnssFormatNames{{
    {"auto", GnssSection::Format::kAuto},
    {"novatel", GnssSection::Format::kNovatel},
    {"nmea", GnssSection::Format::kNmea},
    {"ins_csv", GnssSection::Format::kInsCsv},
}};
/// The byte-stream decoder's format for `format`.
[[nodiscard]] gnss::StreamFormat stream_format(GnssSection::Format format) noexcept;

/// The spellings of `gnss.stamp` and of decode-gnss's --stamp.
inline constexpr std::array<config::EnumName<gnss::StampSource>, 2> kGnssStampNames{{
    {"sensor", gnss::StampSource::kSensor},
    {"receive", gnss::StampSource::kReceive},
}};

/// The spellings of the INS CSV conventions: the `gnss.ins_*` keys, and decode-gnss's
/// --ins-* options (which also take '-' for '_', e.g. unix-ns).
inline constexpr std::array<config::EnumName<gnss::InsCsvConfig::TimeFormat>, 4> kInsTimeNames{{
    {"gps", gnss::InsCsvConfig::TimeFormat::kGpsSeconds},
    {"gps_week", gnss::InsCsvConfig::TimeFormat::kGpsWeekSeconds},
    {"unix", gnss::InsCsvConfig::TimeFormat::kUnixSeconds},
    {"unix_ns", gnss::InsCsvConfig::TimeFormat::kUnixNanoseconds},
}};
inline constexpr std::array<config::EnumName<gnss::InsCsvConfig::AngleUnit>, 2> kInsAngleNames{{
    {"deg", gnss::InsCsvConfig::AngleUnit::kDegrees},
    {"rad", gnss::InsCsvConfig::AngleUnit::kRadians},
}};
inline constexpr std::array<config::EnumName<gnss::InsCsvConfig::HeadingConvention>, 2> kInsHeadingNames{{
    {"azimuth", gnss::InsCsvConfig::HeadingConvention::kAzimuth},
    {"enu", gnss::InsCsvConfig::HeadingConvention::kEnuYaw},
}};
inline constexpr std::array<config::EnumName<gnss::InsCsvConfig::PitchConvention>, 2> kInsPitchNames{{
    {"nose_up", gnss::InsCsvConfig::PitchConvention::kNoseUpPositive},
    {"nose_down", gnss::InsCsvConfig::PitchConvention::kNoseDownPositive},
}};

/// A surveyed pose of the body origin (`fixed_pose:`, RSUs).
struct FixedPoseSection {
  bool enabled = false;              ///< true when the section is present
  geodesy::GeoPoint position{0, 0, 0};  ///< WGS84 [deg, deg, m above the ellipsoid]
  double roll_deg = 0.0;             ///< [deg]
  double pitch_deg = 0.0;            ///< [deg], nose down positive (README "Frames")
  double yaw_deg = 0.0;              ///< ENU yaw [deg]: 0 = east, counter-clockwise
};
void bind(config::Node& node, FixedPoseSection& section);

/// The CAN input (`can:`).
struct CanSection {
  /// Where frames come from (spellings: kCanInputNames).
  enum class Input : std::uint8_t { kNone, kLog, kRosbag2, kSocketCan, kUdp };
  Input input = Input::kNone;        ///< none | log | rosbag2 | socketcan | udp
  std::filesystem::path path;        ///< log: candump -l file; rosbag2: bag; relative to source.data_dir
  std::string topic;                 ///< rosbag2: can_msgs/Frame topic; empty = the only one
  std::string interface = "can0";    ///< socketcan: the interface; udp: the name the frames carry
  int port = 20000;                  ///< udp: local port of the cannelloni datagrams (1..65535)
  std::string bind_address = "0.0.0.0";  ///< udp: local IPv4 address to bind
  std::string multicast_group;           ///< udp: join this IPv4 group when non-empty
  std::filesystem::path dbc;         ///< DBC database, relative to the config file
  std::filesystem::path mapping;     ///< YAML holding the VehicleStateConfig, relative to the config file
  std::string mapping_section = "vehicle_state";  ///< dotted key of it in `mapping`
  StampSource stamp = StampSource::kSensorElseReceive;  ///< receive | sensor | sensor_else_receive (kStampSourceNames)
  DurationNs publish_period_ns = 20 * kNsPerMs;  ///< at most one VehicleState per period [ns]
};
void bind(config::Node& node, CanSection& section);

/// The spellings of `can.input`.
inline constexpr std::array<config::EnumName<CanSection::Input>, 5> kCanInputNames{{
    {"none", CanSection::Input::kNone},
    {"log", CanSection::Input::kLog},
    {"rosbag2", CanSection::Input::kRosbag2},
    {"socketcan", CanSection::Input::kSocketCan},
    {"udp", CanSection::Input::kUdp},
}};

/// Topic names (`topics:`).
struct TopicsSection {
  std::string detections = "cooptraj/detections";
  std::string ego_state = "cooptraj/ego_state";
  std::string vehicle_state = "cooptraj/vehicle_state";
  std::string agent_status = "cooptraj/agent_status";
  std::string camera_image = "cooptraj/camera/image";
};
void bind(config::Node& node, TopicsSection& section);

/// QoS profile per topic (`qos:`): sensor_stream | reliable.
struct QosSection {
  std::string detections = "reliable";
  std::string ego_state = "reliable";
  std::string vehicle_state = "reliable";
  std::string agent_status = "reliable";
  std::string camera_image = "sensor_stream";
};
void bind(config::Node& node, QosSection& section);

/// Recording of the raw sensor streams (`record:`) into a rosbag2 bag, from
/// the drivers (sensor_bag::SensorRecorder): Velodyne packets, GNSS/INS bytes, CAN frames.
struct RecordSection {
  std::filesystem::path directory;   ///< bag directory (must not exist or be empty); empty = no recording
  std::string topic_prefix;          ///< ROS namespace of the topics; empty = "/<agent.id>"
  std::uint64_t max_bag_size_bytes = 0;  ///< start a new .db3 at this size [bytes] (YAML: max_bag_size_mib); 0 = never
  DurationNs max_bag_duration_ns = 0;    ///< start a new .db3 after this much receive time [ns]; 0 = never
  DurationNs commit_interval_ns = 200 * kNsPerMs;  ///< commit period: what a crash can lose [ns]
};
void bind(config::Node& node, RecordSection& section);

/// Faults injected on purpose (`fault:`), for robustness runs: what the
/// fusion server must survive. Off by default.
struct FaultSection {
  double pose_noise_m = 0.0;          ///< Gaussian error of each frame's sensor_pose, x and y [m] (sigma)
  double pose_noise_deg = 0.0;        ///< ... and of its yaw [deg] (sigma)
  /// Added to each frame's receive stamp [ns]: the frame reaches the server this much later
  /// in data time (what a data-clock server sees of a slow link).
  DurationNs extra_latency_ns = 0;
  std::uint64_t seed = 1;             ///< of the pose noise
};
void bind(config::Node& node, FaultSection& section);

/// Everything the sensor path reads besides the common sections.
struct SensorConfig {
  LidarSection lidar;
  GnssSection gnss;
  FixedPoseSection fixed_pose;
  CanSection can;
  DetectionStageConfig detection;       ///< `detection:` backend (geometric | cnn_seg) and detector keys
  TopicsSection topics;
  QosSection qos;
  RecordSection record;                 ///< `record:` raw sensor recording (off without a directory)
  FaultSection fault;                   ///< `fault:` injected pose noise / latency (robustness runs)
  /// `camera:` (camera::CameraConfig keys; source relative to source.data_dir when a file): JPEG
  /// frames published on topics.camera_image and recorded with the raw sensor streams. Not used
  /// for detection; paced by the device (or camera.file_realtime), not by the replay timeline.
  bool camera_enabled = false;
  camera::CameraConfig camera;
  /// Agent (LiDAR / CAN) clock minus GNSS time [ns]: a LiDAR stamp t is looked
  /// up in the pose buffer at t - clock_offset. Reported in AgentStatus.
  DurationNs clock_offset_ns = 0;
};

/// Binds the sensor sections (lidar, gnss, fixed_pose, can, detection, topics,
/// qos, clock_offset) of the root node. Present-but-unused sections are still
/// validated.
void bind_sensor_sections(config::Node& root, SensorConfig& config);

}  // namespace cooptraj::edge
