#pragma once
// Field lists of every message struct, in IDL order, shared by both backends'
// conversions (idl/cooptraj_msgs.idl <-> common messages.hpp). Each list takes
// five macros, one per field kind:
//   SCALAR(f)   numbers, booleans and enums (enums travel as their underlying value)
//   STRING(f)   std::string <-> IDL string
//   ARRAY(f)    std::array<double, N> <-> IDL double[N]
//   STRUCT(f)   a nested struct
//   SEQ(f)      std::vector<S> <-> IDL sequence<S> of structs
//   BYTES(f)    std::vector<std::uint8_t> <-> IDL sequence<octet>
// Keep these in step with the IDL: the interop tests fill every field with a
// distinct value and compare, so a missing field fails them.

#define COOPTRAJ_FIELDS_MessageHeader(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) \
  STRING(agent_id) SCALAR(sensor_stamp_ns) SCALAR(receive_stamp_ns) STRING(frame_id) SCALAR(sequence_number)

#define COOPTRAJ_FIELDS_Pose3D(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) \
  SCALAR(x) SCALAR(y) SCALAR(z) SCALAR(roll) SCALAR(pitch) SCALAR(yaw)

#define COOPTRAJ_FIELDS_DetectedBox(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES)                               \
  SCALAR(center_x) SCALAR(center_y) SCALAR(center_z) SCALAR(length) SCALAR(width) SCALAR(height) \
  SCALAR(yaw) SCALAR(score) SCALAR(class_label) SCALAR(point_count) SCALAR(capture_offset_ns) ARRAY(position_covariance) \
  SCALAR(visible_length) SCALAR(visible_width)

#define COOPTRAJ_FIELDS_DetectionArray(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) \
  STRUCT(header) STRUCT(sensor_pose) SEQ(boxes)

#define COOPTRAJ_FIELDS_EgoState(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES)                                     \
  STRUCT(header) SCALAR(latitude_deg) SCALAR(longitude_deg) SCALAR(altitude_m) SCALAR(utm_x) SCALAR(utm_y) \
  SCALAR(utm_z) SCALAR(utm_zone) SCALAR(utm_north) SCALAR(roll) SCALAR(pitch) SCALAR(yaw)                 \
  SCALAR(velocity_east) SCALAR(velocity_north) SCALAR(velocity_up) SCALAR(yaw_rate) SCALAR(fix_quality)   \
  ARRAY(position_covariance)

#define COOPTRAJ_FIELDS_CanSignal(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) STRING(name) SCALAR(value)

#define COOPTRAJ_FIELDS_VehicleState(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) \
  STRUCT(header) SCALAR(speed_mps) SCALAR(yaw_rate) SCALAR(steering_angle) SCALAR(gear) SEQ(signals)

#define COOPTRAJ_FIELDS_TrackedObject(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES)                                 \
  SCALAR(track_id) SCALAR(track_status) SCALAR(class_label) SCALAR(score) SCALAR(x) SCALAR(y) SCALAR(z)   \
  SCALAR(velocity_x) SCALAR(velocity_y) SCALAR(acceleration_x) SCALAR(acceleration_y) SCALAR(speed)       \
  SCALAR(acceleration) SCALAR(heading) SCALAR(yaw_rate) SCALAR(length) SCALAR(width) SCALAR(height)       \
  SCALAR(lanelet_id) SCALAR(lane_id) SCALAR(lane_count) SCALAR(frenet_s) SCALAR(frenet_d) SCALAR(age_frames) \
  SCALAR(hits)

#define COOPTRAJ_FIELDS_TrackArray(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) STRUCT(header) SEQ(tracks)

#define COOPTRAJ_FIELDS_AgentStatus(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES)                                     \
  STRUCT(header) SCALAR(agent_kind) SCALAR(health) STRING(message) SCALAR(lidar_rate_hz) SCALAR(gnss_rate_hz) \
  SCALAR(can_rate_hz) SCALAR(detection_rate_hz) SCALAR(packets_received) SCALAR(packets_dropped)             \
  SCALAR(decode_errors) SCALAR(frames_dropped) SCALAR(clock_offset_ns) SCALAR(clock_offset_source)               \
  SCALAR(gnss_latency_ns)

#define COOPTRAJ_FIELDS_CompressedImage(SCALAR, STRING, ARRAY, STRUCT, SEQ, BYTES) \
  STRUCT(header) STRING(format) SCALAR(width) SCALAR(height) BYTES(data)

// Applies M(Type) to every struct, nested ones first.
#define COOPTRAJ_FOR_EACH_STRUCT(M) \
  M(MessageHeader) M(Pose3D) M(DetectedBox) M(DetectionArray) M(EgoState) M(CanSignal) M(VehicleState) \
  M(TrackedObject) M(TrackArray) M(AgentStatus) M(CompressedImage)

#include <type_traits>

namespace cooptraj::dds::detail {

/// Domain value -> wire value (enums to their underlying type).
template <typename T>
constexpr auto to_wire(const T& value) {
  if constexpr (std::is_enum_v<T>) {
    return static_cast<std::underlying_type_t<T>>(value);
  } else {
    return value;
  }
}

/// Wire value -> domain field (enums from their underlying type).
template <typename D, typename W>
constexpr void from_wire(D& out, const W& in) {
  out = static_cast<D>(in);
}

}  // namespace cooptraj::dds::detail
