#pragma once
/// @file raw_messages.hpp
/// Hand-written CDR (XCDR1, plain CDR) of the two ROS 2 message types the edge
/// agent records its raw CAN and GNSS/INS streams as, and their mapping from /
/// to CoopTraj's driver types. Pure: bytes in, bytes out.
///
///  - can_msgs/msg/Frame (ros2 can_msgs): std_msgs/Header header, uint32 id,
///    bool is_rtr, bool is_extended, bool is_error, uint8 dlc, uint8[8] data.
///  - cooptraj_msgs/msg/RawBytes (ours, msg/RawBytes.msg): std_msgs/Header
///    header, uint8[] data.
///
/// Encoding writes little-endian CDR (encapsulation 00 01 00 00). Decoding
/// accepts little- and big-endian plain CDR (00 01 / 00 00); every length is
/// checked against the buffer and nothing past it is read. Alignment is
/// relative to the first byte after the 4-byte encapsulation header; strings
/// are uint32 length (including the terminating NUL), the characters, NUL.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"

namespace cooptraj::sensor_bag {

/// ROS type name of a CAN frame message.
inline constexpr std::string_view kCanFrameType = "can_msgs/msg/Frame";
/// ROS type name of a raw byte-stream message.
inline constexpr std::string_view kRawBytesType = "cooptraj_msgs/msg/RawBytes";
/// ROS type name of a Velodyne scan message (codec in cooptraj/lidar/velodyne_scan_cdr.hpp).
inline constexpr std::string_view kVelodyneScanType = "velodyne_msgs/msg/VelodyneScan";
/// ROS 2 type of a compressed camera frame (what image_transport's compressed plugin publishes).
inline constexpr std::string_view kCompressedImageType = "sensor_msgs/msg/CompressedImage";

/// std_msgs/msg/Header.
struct RosHeader {
  /// builtin_interfaces/Time as [ns since epoch]; encodable range: int32 seconds.
  TimestampNs stamp_ns = 0;
  std::string frame_id;
  bool operator==(const RosHeader&) const = default;
};

/// can_msgs/msg/Frame, field by field.
struct CanFrameMessage {
  RosHeader header;
  std::uint32_t id = 0;
  bool is_rtr = false;
  bool is_extended = false;
  bool is_error = false;
  std::uint8_t dlc = 0;                  ///< payload length [bytes] (classic CAN: 0..8)
  std::array<std::uint8_t, 8> data{};    ///< first `dlc` bytes valid
  bool operator==(const CanFrameMessage&) const = default;
};

/// cooptraj_msgs/msg/RawBytes.
struct RawBytesMessage {
  RosHeader header;
  std::vector<std::uint8_t> data;
  bool operator==(const RawBytesMessage&) const = default;
};

/// sensor_msgs/msg/CompressedImage: header, format ("jpeg", "png"), data.
struct CompressedImageMessage {
  RosHeader header;
  std::string format;
  std::vector<std::uint8_t> data;
  bool operator==(const CompressedImageMessage&) const = default;
};

/// sensor_msgs/CompressedImage as little-endian CDR (kOutOfRange for a stamp outside builtin_interfaces/Time).
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_compressed_image_cdr(const CompressedImageMessage& message);
/// Parses it (LE or BE); kTruncated / kInvalidArgument like the other parsers.
[[nodiscard]] Result<CompressedImageMessage> parse_compressed_image_cdr(std::span<const std::uint8_t> bytes);

/// Serialises `message` as little-endian CDR with its 4-byte encapsulation
/// header. kOutOfRange when the stamp's seconds do not fit builtin_interfaces/Time (int32).
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_can_frame_cdr(const CanFrameMessage& message);
/// Parses a serialised can_msgs/msg/Frame (from its encapsulation header on).
/// kTruncated when the buffer ends early; kInvalidArgument on an unknown
/// encapsulation, a string without its NUL, a bool that is neither 0 nor 1 or
/// a nanosec field >= 1e9.
[[nodiscard]] Result<CanFrameMessage> parse_can_frame_cdr(std::span<const std::uint8_t> bytes);

/// Serialises `message` as little-endian CDR (see encode_can_frame_cdr for errors).
[[nodiscard]] Result<std::vector<std::uint8_t>> encode_raw_bytes_cdr(const RawBytesMessage& message);
/// Parses a serialised cooptraj_msgs/msg/RawBytes (errors as parse_can_frame_cdr).
[[nodiscard]] Result<RawBytesMessage> parse_raw_bytes_cdr(std::span<const std::uint8_t> bytes);

/// The message of a classic CAN frame: header.frame_id = interface,
/// header.stamp = sensor stamp when present, else receive stamp; dlc = len
/// (the requested DLC of a remote frame). kInvalidArgument for a CAN FD frame
/// (can_msgs/Frame has no place for it) or len > 8; kOutOfRange for a stamp
/// outside builtin_interfaces/Time.
[[nodiscard]] Result<CanFrameMessage> to_can_frame_message(const can::CanFrame& frame);
/// The CanFrame of a message. `receive_stamp_ns`: the host receive time (the
/// bag's timestamp); `sensor_stamp_ns`: the device stamp, 0 = none.
/// kOutOfRange when dlc > 8 or the id does not fit its format (11 / 29 bits).
[[nodiscard]] Result<can::CanFrame> from_can_frame_message(const CanFrameMessage& message,
                                                           TimestampNs receive_stamp_ns,
                                                           TimestampNs sensor_stamp_ns);

/// The message of a GNSS/INS byte chunk: header.stamp = receive stamp (0 when
/// the chunk has no receive time), header.frame_id = decimal stream_id.
/// A chunk with has_receive_time and a receive stamp of exactly 0 reads back
/// as having none. kOutOfRange for a stamp outside builtin_interfaces/Time.
[[nodiscard]] Result<RawBytesMessage> to_raw_bytes_message(const gnss_io::ByteChunk& chunk);
/// The chunk of a message (inverse of to_raw_bytes_message). An empty
/// frame_id is stream 0; kInvalidArgument when frame_id is not a decimal uint32.
[[nodiscard]] Result<gnss_io::ByteChunk> from_raw_bytes_message(RawBytesMessage message);

}  // namespace cooptraj::sensor_bag
