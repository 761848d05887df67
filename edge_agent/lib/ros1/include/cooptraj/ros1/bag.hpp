#pragma once
/// @file bag.hpp
/// The ROS 1 bag adapter: opens a ROS 1 bag (any chunk compression) through
/// Debian's rosbag_storage, selects messages by topic or by type, and hands out
/// sensor_msgs/PointCloud2, NavSatFix and Imu as plain CoopTraj structs.
///
/// No ROS header is included here. The ROS code is one C++17 translation unit
/// (Debian's message headers use std::allocator<void>::rebind, removed in
/// C++20); this header is C++17-clean so that unit and C++20 users share it.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::ros1 {

/// sensor_msgs/PointField datatype codes.
namespace point_field {
inline constexpr std::uint8_t kInt8 = 1;     ///< INT8
inline constexpr std::uint8_t kUint8 = 2;    ///< UINT8
inline constexpr std::uint8_t kInt16 = 3;    ///< INT16
inline constexpr std::uint8_t kUint16 = 4;   ///< UINT16
inline constexpr std::uint8_t kInt32 = 5;    ///< INT32
inline constexpr std::uint8_t kUint32 = 6;   ///< UINT32
inline constexpr std::uint8_t kFloat32 = 7;  ///< FLOAT32
inline constexpr std::uint8_t kFloat64 = 8;  ///< FLOAT64
}  // namespace point_field

/// One sensor_msgs/PointField as stored.
struct PointField {
  std::string name;
  std::uint32_t offset = 0;   ///< from the start of a point [bytes]
  std::uint8_t datatype = 0;  ///< a point_field::k* code, or whatever the bag holds
  std::uint32_t count = 0;    ///< elements in the field
};

/// sensor_msgs/PointCloud2: the layout and the point bytes, undecoded.
struct PointCloud2 {
  TimestampNs stamp_ns = 0;        ///< header.stamp [ns since epoch]
  std::string frame_id;            ///< header.frame_id
  std::uint32_t height = 0;        ///< rows
  std::uint32_t width = 0;         ///< points per row
  std::vector<PointField> fields;  ///< the layout of one point
  bool is_bigendian = false;       ///< byte order of the field values
  std::uint32_t point_step = 0;    ///< one point [bytes]
  std::uint32_t row_step = 0;      ///< one row [bytes]
  std::vector<std::uint8_t> data;  ///< height rows of row_step bytes (as stored: may be short)
  bool is_dense = false;           ///< no invalid points
};

/// sensor_msgs/NavSatFix.
struct NavSatFix {
  TimestampNs stamp_ns = 0;  ///< header.stamp [ns since epoch]
  std::string frame_id;      ///< header.frame_id
  /// status.status: -1 NO_FIX, 0 FIX, 1 SBAS_FIX, 2 GBAS_FIX.
  std::int8_t status = -1;
  std::uint16_t service = 0;  ///< status.service (GPS 1, GLONASS 2, COMPASS 4, GALILEO 8)
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;                         ///< above the WGS-84 ellipsoid (REP-145) [m]
  std::array<double, 9> position_covariance_m2{};  ///< ENU, row-major [m^2]
  /// position_covariance_type: 0 UNKNOWN, 1 APPROXIMATED, 2 DIAGONAL_KNOWN, 3 KNOWN.
  std::uint8_t position_covariance_type = 0;
};

/// geometry_msgs/Quaternion.
struct Quaternion {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double w = 1.0;
};

/// geometry_msgs/Vector3.
struct Vector3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// sensor_msgs/Imu (frames and conventions of REP-103 / REP-145).
struct Imu {
  TimestampNs stamp_ns = 0;  ///< header.stamp [ns since epoch]
  std::string frame_id;      ///< header.frame_id
  Quaternion orientation;
  std::array<double, 9> orientation_covariance{};          ///< [rad^2]; element 0 = -1: no orientation
  Vector3 angular_velocity_rps;                            ///< [rad/s]
  std::array<double, 9> angular_velocity_covariance{};     ///< element 0 = -1: no angular velocity
  Vector3 linear_acceleration_mps2;                        ///< [m/s^2]
  std::array<double, 9> linear_acceleration_covariance{};  ///< element 0 = -1: no acceleration
};

/// The message types the adapter converts.
enum class MessageType { kPointCloud2, kNavSatFix, kImu };

/// The ROS type name of `type`, e.g. "sensor_msgs/PointCloud2".
[[nodiscard]] std::string_view type_name(MessageType type) noexcept;

/// What to read.
struct BagQuery {
  /// Non-empty: every message of these topics, whatever its type; empty: the messages of `types`.
  std::vector<std::string> topics;
  /// The types converted (and, when `topics` is empty, the ones selected). A message
  /// of another type, selected by its topic, comes out unconverted.
  std::vector<MessageType> types;
};

/// One message of the selection.
struct BagMessage {
  std::string topic;
  TimestampNs record_ns = 0;  ///< the bag's record time [ns since epoch]
  std::string datatype;       ///< ROS type name as stored, e.g. "sensor_msgs/Imu"
  /// The converted message; std::monostate for a type `BagQuery::types` does not hold.
  std::variant<std::monostate, PointCloud2, NavSatFix, Imu> message;
};

/// Sequential reader of the messages a BagQuery selects, in record time order.
/// Not thread-safe.
class BagReader {
 public:
  /// Opens and indexes the bag. Throws cooptraj::IoError
  /// "<path>: not a readable ROS 1 bag: <why>" when rosbag_storage cannot.
  BagReader(const std::filesystem::path& path, const BagQuery& query);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// Number of messages in the selection.
  [[nodiscard]] std::size_t size() const noexcept;

  /// true: `out` holds the next message; false: the end. A status error: the
  /// message (its topic, record time and datatype are in `out`) could not be
  /// read or deserialised and is skipped; the next call goes on after it.
  [[nodiscard]] Result<bool> next(BagMessage& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cooptraj::ros1
