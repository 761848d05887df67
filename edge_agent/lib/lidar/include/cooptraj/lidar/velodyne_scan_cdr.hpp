#pragma once
/// @file velodyne_scan_cdr.hpp
/// Parses a CDR-serialised ROS 2 velodyne_msgs/msg/VelodyneScan (as stored in
/// rosbag2): std_msgs/Header header, VelodynePacket[] packets with
/// VelodynePacket = {builtin_interfaces/Time stamp, uint8[1206] data}.
/// Little- and big-endian CDR encapsulations are accepted; every length is
/// checked against the buffer.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::lidar {

/// One packet of a scan message.
struct VelodyneScanPacket {
  TimestampNs stamp_ns = 0;             ///< packet stamp from the driver
  std::vector<std::uint8_t> data;       ///< 1206 bytes
};

/// A decoded VelodyneScan message.
struct VelodyneScanMessage {
  TimestampNs header_stamp_ns = 0;
  std::string frame_id;
  std::vector<VelodyneScanPacket> packets;
};

/// Parses the serialised message (starting with the 4-byte CDR encapsulation
/// header). kTruncated when a length runs past the end, kInvalidArgument on an
/// unknown encapsulation or an implausible count.
Result<VelodyneScanMessage> parse_velodyne_scan_cdr(std::span<const std::uint8_t> bytes);

/// Serialises a message as little-endian CDR (for tests and tools).
std::vector<std::uint8_t> encode_velodyne_scan_cdr(const VelodyneScanMessage& message);

}  // namespace cooptraj::lidar
