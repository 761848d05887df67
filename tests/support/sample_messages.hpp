#pragma once
// Sample messages with every field set to a distinct, non-default value, so
// that an equality check after a round trip catches any field a conversion
// forgets or swaps.

#include <cstdint>

#include "cooptraj/common/messages.hpp"

namespace cooptraj::testing {

inline MessageHeader sample_header(std::uint32_t seq) {
  MessageHeader h;
  h.agent_id = "cav" + std::to_string(seq % 3 + 1);
  h.sensor_stamp_ns = 1'700'000'000'123'456'789LL + seq;
  h.receive_stamp_ns = 1'700'000'000'133'456'789LL + seq;
  h.frame_id = "lidar_top";
  h.sequence_number = seq;
  return h;
}

inline Covariance3 sample_covariance(double base) {
  Covariance3 c{};
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = base + 0.01 * static_cast<double>(i + 1);
  return c;
}

inline DetectionArray sample_detection_array(std::uint32_t seq) {
  DetectionArray m;
  m.header = sample_header(seq);
  m.sensor_pose = {368123.25, 3770456.5, 101.75, 0.01, -0.02, 1.234};
  for (int i = 0; i < 3; ++i) {
    DetectedBox b;
    b.center_x = 10.5 + i;
    b.center_y = -3.25 - i;
    b.center_z = 0.8 + 0.1 * i;
    b.length = 4.6 + 0.01 * i;
    b.width = 1.9;
    b.height = 1.55;
    b.yaw = 0.3 - 0.1 * i;
    b.score = 0.875F - 0.125F * static_cast<float>(i);
    b.class_label = i == 2 ? ObjectClass::kTruck : ObjectClass::kCar;
    b.point_count = 250U + static_cast<std::uint32_t>(i);
    b.capture_offset_ns = 12'345'678 + static_cast<std::int32_t>(i) * 1000;
    b.position_covariance = sample_covariance(0.1 * (i + 1));
    b.visible_length = 2.25F + 0.5F * static_cast<float>(i);
    b.visible_width = 1.75F - 0.25F * static_cast<float>(i);
    m.boxes.push_back(b);
  }
  return m;
}

inline EgoState sample_ego_state(std::uint32_t seq) {
  EgoState m;
  m.header = sample_header(seq);
  m.latitude_deg = 34.0689123;
  m.longitude_deg = -118.4452456;
  m.altitude_m = 120.125;
  m.utm_x = 368123.456;
  m.utm_y = 3770456.789;
  m.utm_z = 120.125;
  m.utm_zone = 11;
  m.utm_north = true;
  m.roll = 0.011;
  m.pitch = -0.022;
  m.yaw = 1.57;
  m.velocity_east = 25.5;
  m.velocity_north = -1.25;
  m.velocity_up = 0.05;
  m.yaw_rate = 0.015;
  m.fix_quality = FixQuality::kRtkFixed;
  m.position_covariance = sample_covariance(0.0004);
  return m;
}

inline VehicleState sample_vehicle_state(std::uint32_t seq) {
  VehicleState m;
  m.header = sample_header(seq);
  m.speed_mps = 27.75;
  m.yaw_rate = -0.0125;
  m.steering_angle = 0.0375;
  m.gear = Gear::kDrive;
  m.signals = {{"WhlRr_W_Meas", 27.5}, {"WhlRl_W_Meas", 27.25}, {"SteWhlRelInit_An_Sns", -1.5}};
  return m;
}

inline TrackArray sample_track_array(std::uint32_t seq) {
  TrackArray m;
  m.header = sample_header(seq);
  for (int i = 0; i < 2; ++i) {
    TrackedObject t;
    t.track_id = 9'000'000'000ULL + static_cast<std::uint64_t>(i);
    t.track_status = i == 0 ? TrackStatus::kConfirmed : TrackStatus::kCoasting;
    t.class_label = ObjectClass::kCar;
    t.score = 0.75F;
    t.x = 120.5 + i;
    t.y = -45.25;
    t.z = 0.75;
    t.velocity_x = 25.125;
    t.velocity_y = 0.5;
    t.acceleration_x = -0.25;
    t.acceleration_y = 0.125;
    t.speed = 25.13;
    t.acceleration = -0.24;
    t.heading = 0.0199;
    t.yaw_rate = 0.001;
    t.length = 4.7;
    t.width = 1.85;
    t.height = 1.5;
    t.lanelet_id = 1234567 + i;
    t.lane_id = 2;
    t.lane_count = 3;
    t.frenet_s = 1520.75;
    t.frenet_d = -0.35;
    t.age_frames = 42;
    t.hits = 40;
    m.tracks.push_back(t);
  }
  return m;
}

inline AgentStatus sample_agent_status(std::uint32_t seq) {
  AgentStatus m;
  m.header = sample_header(seq);
  m.agent_kind = AgentKind::kRsu;
  m.health = Health::kDegraded;
  m.message = "gnss float fix";
  m.lidar_rate_hz = 9.98F;
  m.gnss_rate_hz = 100.5F;
  m.can_rate_hz = 50.25F;
  m.detection_rate_hz = 9.75F;
  m.packets_received = 123456789012ULL;
  m.packets_dropped = 17;
  m.decode_errors = 3;
  m.frames_dropped = 2;
  m.clock_offset_ns = -4'500'000;
  m.clock_offset_source = ClockOffsetSource::kGnss;
  m.gnss_latency_ns = 1'250'000;
  return m;
}

/// `bytes` of image data: 12 kB fits one 16 kB datagram, 70 kB needs fragments.
inline CompressedImage sample_compressed_image(std::uint32_t seq, std::size_t bytes = 12'000) {
  CompressedImage m;
  m.header = sample_header(seq);
  m.header.frame_id = "camera_front";
  m.format = "jpeg";
  m.width = 640;
  m.height = 480;
  m.data.resize(bytes);
  for (std::size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<std::uint8_t>((i * 7 + seq) & 0xFF);
  return m;
}

/// The sample of type T with sequence number `seq`.
template <typename T> T sample(std::uint32_t seq);
template <> inline DetectionArray sample<DetectionArray>(std::uint32_t s) { return sample_detection_array(s); }
template <> inline EgoState sample<EgoState>(std::uint32_t s) { return sample_ego_state(s); }
template <> inline VehicleState sample<VehicleState>(std::uint32_t s) { return sample_vehicle_state(s); }
template <> inline TrackArray sample<TrackArray>(std::uint32_t s) { return sample_track_array(s); }
template <> inline AgentStatus sample<AgentStatus>(std::uint32_t s) { return sample_agent_status(s); }
template <> inline CompressedImage sample<CompressedImage>(std::uint32_t s) { return sample_compressed_image(s); }

}  // namespace cooptraj::testing
