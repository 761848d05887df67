// The edge agent's sensor sections (lidar, gnss, fixed_pose, can, detection,
// topics, qos, clock_offset): defaults, every key, and errors that name the key.

#include "cooptraj/edge/sensor_config.hpp"

#include <gtest/gtest.h>

#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::edge {
namespace {

/// A file that is only the sensor sections.
struct SensorFile {
  SensorConfig sensors;
};
void bind(config::Node& n, SensorFile& f) { bind_sensor_sections(n, f.sensors); }

SensorConfig load(const std::string& yaml) { return config::load_string<SensorFile>(yaml, "agent.yaml").sensors; }

std::string error_of(const std::string& yaml) {
  try {
    (void)load(yaml);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

constexpr const char* kMinimal = "lidar: {path: cav1/lidar.pcap}\ngnss: {path: cav1/ins.csv, format: ins_csv}\n";

TEST(SensorConfig, MinimalFileTakesTheDefaults) {
  const SensorConfig c = load(kMinimal);
  EXPECT_EQ(c.lidar.input, LidarSection::Input::kPcap);
  EXPECT_EQ(c.lidar.model, "vlp32c");
  EXPECT_EQ(c.lidar.time_source, lidar::PacketTimeSource::kSensorTopOfHour);
  EXPECT_EQ(c.lidar.return_mode, lidar::ReturnSelection::kStrongest);
  EXPECT_EQ(c.lidar.queue_rotations, 2U);
  EXPECT_FALSE(c.lidar.deskew);
  EXPECT_EQ(c.gnss.input, GnssSection::Input::kFile);
  EXPECT_EQ(c.gnss.stamp, gnss::StampSource::kSensor);
  EXPECT_EQ(c.gnss.max_extrapolation_ns, 100 * kNsPerMs);
  EXPECT_EQ(c.gnss.wait_for_pose_ns, 300 * kNsPerMs);
  EXPECT_FALSE(c.fixed_pose.enabled);
  EXPECT_EQ(c.can.input, CanSection::Input::kNone);
  EXPECT_EQ(c.can.stamp, StampSource::kSensorElseReceive);
  EXPECT_EQ(c.topics.detections, "cooptraj/detections");
  EXPECT_EQ(c.qos.vehicle_state, "reliable");
  EXPECT_EQ(c.clock_offset_ns, 0);
}

TEST(SensorConfig, ReadsEverySection) {
  const SensorConfig c = load(
      "clock_offset: -4ms\n"
      "lidar: {input: udp, port: 2369, multicast_group: 239.0.0.1, model: vlp16, time_source: receipt,\n"
      "        return_mode: dual, scan_phase_deg: 180, deskew: true, queue_rotations: 4}\n"
      "gnss: {input: udp, format: novatel, port: 3002, max_extrapolation: 50ms, wait_for_pose: 1s,\n"
      "       buffer_samples: 100}\n"
      "can: {input: socketcan, interface: vcan0, dbc: a.dbc, mapping: m.yaml, publish_period: 100ms, stamp: receive}\n"
      "detection: {ground: {sensor_height_m: 5.0}, min_score: 0.3}\n"
      "topics: {detections: x/detections}\n"
      "qos: {ego_state: sensor_stream}\n");
  EXPECT_EQ(c.clock_offset_ns, -4 * kNsPerMs);
  EXPECT_EQ(c.lidar.input, LidarSection::Input::kUdp);
  EXPECT_EQ(c.lidar.time_source, lidar::PacketTimeSource::kReceipt);
  EXPECT_EQ(c.lidar.return_mode, lidar::ReturnSelection::kDual);
  EXPECT_EQ(c.lidar.port, 2369);
  EXPECT_EQ(c.lidar.multicast_group, "239.0.0.1");
  EXPECT_EQ(c.lidar.model, "vlp16");
  EXPECT_TRUE(c.lidar.deskew);
  EXPECT_EQ(c.lidar.queue_rotations, 4U);
  EXPECT_EQ(c.gnss.input, GnssSection::Input::kUdp);
  EXPECT_EQ(c.gnss.format, GnssSection::Format::kNovatel);
  EXPECT_EQ(c.gnss.max_extrapolation_ns, 50 * kNsPerMs);
  EXPECT_EQ(c.gnss.wait_for_pose_ns, kNsPerSecond);
  EXPECT_EQ(c.gnss.buffer_samples, 100U);
  EXPECT_EQ(c.can.input, CanSection::Input::kSocketCan);
  EXPECT_EQ(c.can.stamp, StampSource::kReceive);
  EXPECT_EQ(c.can.interface, "vcan0");
  EXPECT_EQ(c.can.publish_period_ns, 100 * kNsPerMs);
  EXPECT_DOUBLE_EQ(c.detection.detector.ground.sensor_height_m, 5.0);
  EXPECT_FLOAT_EQ(c.detection.detector.min_score, 0.3F);
  EXPECT_EQ(c.detection.backend, DetectionStageConfig::Backend::kGeometric);
  EXPECT_EQ(c.topics.detections, "x/detections");
  EXPECT_EQ(c.topics.ego_state, "cooptraj/ego_state");
  EXPECT_EQ(c.qos.ego_state, "sensor_stream");
}

TEST(SensorConfig, FixedPoseReplacesGnss) {
  const SensorConfig c = load(
      "lidar: {path: rsu/lidar.pcap}\n"
      "gnss: {input: none}\n"
      "fixed_pose: {latitude_deg: 34.07, longitude_deg: -118.44, altitude_m: 105.6, yaw_deg: 17.2}\n");
  EXPECT_TRUE(c.fixed_pose.enabled);
  EXPECT_DOUBLE_EQ(c.fixed_pose.position.latitude_deg, 34.07);
  EXPECT_DOUBLE_EQ(c.fixed_pose.yaw_deg, 17.2);
  EXPECT_NE(error_of("lidar: {path: a.pcap}\ngnss: {input: none}\n").find("fixed_pose"), std::string::npos);
}

TEST(SensorConfig, MissingPathsAndBadValuesNameTheirKeys) {
  EXPECT_NE(error_of("gnss: {path: a.csv}\n").find("missing required key 'lidar.path'"), std::string::npos);
  EXPECT_NE(error_of("lidar: {path: a.pcap}\n").find("missing required key 'gnss.path'"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "can: {input: log, path: c.log, dbc: a.dbc}\n")
                .find("missing required key 'can.mapping'"),
            std::string::npos);
  EXPECT_NE(error_of("lidar: {path: a.pcap, model: hdl64}\ngnss: {path: a.csv}\n").find("lidar.model"),
            std::string::npos);
  EXPECT_NE(error_of("lidar: {path: a.pcap, queue_rotations: 0}\ngnss: {path: a.csv}\n").find("lidar.queue_rotations"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "qos: {detections: best}\n").find("qos.detections"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "lidr: {}\n").find("unknown key 'lidr'"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "detection: {ground: {sensor_hight_m: 2}}\n")
                .find("detection.ground.sensor_hight_m"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kMinimal) + "clock_offset: 3\n").find("clock_offset"), std::string::npos);
}

TEST(SensorConfig, CanOverUdpTakesPortBindAddressAndGroup) {
  const SensorConfig defaults = load(std::string(kMinimal) + "can: {input: udp, dbc: a.dbc, mapping: m.yaml}\n");
  EXPECT_EQ(defaults.can.input, CanSection::Input::kUdp);
  EXPECT_EQ(defaults.can.port, 20000);  // cannelloni's usual port
  EXPECT_EQ(defaults.can.bind_address, "0.0.0.0");
  EXPECT_TRUE(defaults.can.multicast_group.empty());
  const SensorConfig c = load(std::string(kMinimal) +
                              "can: {input: udp, port: 3101, bind_address: 127.0.0.1, multicast_group: 239.1.2.3,\n"
                              "      interface: vcan1, dbc: a.dbc, mapping: m.yaml}\n");
  EXPECT_EQ(c.can.port, 3101);
  EXPECT_EQ(c.can.bind_address, "127.0.0.1");
  EXPECT_EQ(c.can.multicast_group, "239.1.2.3");
  EXPECT_EQ(c.can.interface, "vcan1");
  for (const char* port : {"0", "65536", "-1", "twenty"}) {
    const std::string e = error_of(std::string(kMinimal) + "can: {input: udp, dbc: a.dbc, mapping: m.yaml,\n" +
                                   "      port: " + port + "}\n");
    EXPECT_NE(e.find("agent.yaml:4:"), std::string::npos) << port << ": " << e;
    EXPECT_NE(e.find("can.port"), std::string::npos) << port << ": " << e;
  }
  EXPECT_NE(error_of(std::string(kMinimal) + "can: {input: udp}\n").find("missing required key 'can.dbc'"),
            std::string::npos);
}

TEST(SensorConfig, InsCsvConventionsAndColumnsAreOneSetOfSpellings) {
  const SensorConfig c = load(
      "lidar: {path: a.pcap}\n"
      "gnss: {path: a.csv, format: ins_csv, ins_time: gps_week, ins_angles: rad, ins_heading: enu,\n"
      "       ins_pitch: nose_down, ins_columns: {time: GPSTime, week: GPSWeek, latitude: 'Lat (deg)'}}\n");
  using C = gnss::InsCsvConfig;
  EXPECT_EQ(c.gnss.ins.time_format, C::TimeFormat::kGpsWeekSeconds);
  EXPECT_EQ(c.gnss.ins.angle_unit, C::AngleUnit::kRadians);
  EXPECT_EQ(c.gnss.ins.heading_convention, C::HeadingConvention::kEnuYaw);
  EXPECT_EQ(c.gnss.ins.pitch_convention, C::PitchConvention::kNoseDownPositive);
  EXPECT_EQ(c.gnss.ins.time, "GPSTime");
  EXPECT_EQ(c.gnss.ins.week, "GPSWeek");
  EXPECT_EQ(c.gnss.ins.latitude, "Lat (deg)");
  EXPECT_EQ(c.gnss.ins.longitude, C{}.longitude);  // unmapped fields keep their defaults

  // A value outside the spellings is an error that names file, line and key (no silent default).
  const std::string bad_time = error_of("lidar: {path: a.pcap}\ngnss: {path: a.csv, format: ins_csv, ins_time: gps-week}\n");
  EXPECT_NE(bad_time.find("agent.yaml:2"), std::string::npos) << bad_time;
  EXPECT_NE(bad_time.find("gnss.ins_time"), std::string::npos) << bad_time;
  EXPECT_NE(error_of("lidar: {path: a.pcap}\ngnss: {path: a.csv, ins_columns: {lat: x}}\n").find("unknown field 'lat'"),
            std::string::npos);
  EXPECT_NE(error_of("lidar: {path: a.pcap}\ngnss: {path: a.csv, ins_time: gps_week}\n").find("needs the week column"),
            std::string::npos);
}

TEST(SensorConfig, InsCsvStreamsOverUdpTcpOrSerialWithAConfiguredHeader) {
  const SensorConfig c = load("lidar: {path: a.pcap}\n"
                              "gnss: {input: udp, port: 3001, format: ins_csv, ins_header: 'Time (s),Lat (deg),Long,Alt'}\n");
  EXPECT_EQ(c.gnss.input, GnssSection::Input::kUdp);
  EXPECT_EQ(c.gnss.ins.header, (std::vector<std::string>{"Time (s)", "Lat (deg)", "Long", "Alt"}));
  EXPECT_EQ(stream_format(c.gnss.format), gnss::StreamFormat::kInsCsv);
  // A header without the required columns is refused at the key.
  const std::string missing = error_of("lidar: {path: a.pcap}\ngnss: {input: tcp, format: ins_csv, ins_header: 'Time,Lat'}\n");
  EXPECT_NE(missing.find("gnss.ins_header"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'Long'"), std::string::npos) << missing;
}

}  // namespace
}  // namespace cooptraj::edge
