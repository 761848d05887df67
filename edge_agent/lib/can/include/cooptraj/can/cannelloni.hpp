#pragma once
/// @file cannelloni.hpp
/// The cannelloni UDP format, version 2 (CAN over UDP between a car's gateway
/// and a host), both directions. Everything is big-endian:
///
///     datagram = version u8 (2), op_code u8 (DATA 0, ACK 1, NACK 2), seq_no u8, count u16, count frames
///     frame    = can_id u32 (id | CAN_EFF_FLAG 0x80000000 | CAN_RTR_FLAG 0x40000000 | CAN_ERR_FLAG 0x20000000),
///                len u8 (bit 0x80: CAN FD, then a flags u8), len & 0x7F data bytes (none for a remote frame)
///
/// A count of 0 is an empty datagram (ignored). Pure: no sockets.

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "cooptraj/can/frame.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::can::cannelloni {

inline constexpr std::uint8_t kVersion = 2;
/// cannelloni's op codes; CoopTraj sends and accepts DATA only.
enum class OpCode : std::uint8_t { kData = 0, kAck = 1, kNack = 2 };
/// Header size [bytes].
inline constexpr std::size_t kHeaderBytes = 5;
/// Default largest datagram [bytes]: an Ethernet MTU of 1500 less the IPv4 and UDP headers.
inline constexpr std::size_t kDefaultMaxDatagramBytes = 1472;
/// cannelloni's usual UDP port.
inline constexpr std::uint16_t kDefaultPort = 20000;

/// Why a datagram was (partly) rejected. Stable values: counter keys.
enum class Fault : std::uint8_t {
  kNone = 0,
  kTruncatedHeader,  ///< fewer than kHeaderBytes bytes
  kBadVersion,       ///< version other than kVersion
  kNotData,          ///< op code other than DATA (ACK, NACK, unknown)
  kTruncatedFrame,   ///< the datagram ends inside a frame, or before `count` frames
  kBadLength,        ///< payload length above 8 (classic) / 64 (FD), or not a CAN FD length
  kBadId,            ///< standard id above 0x7FF, remote CAN FD frame, CAN FD error frame
  kTrailingBytes,    ///< bytes after the last of `count` frames
};
/// "truncated_header", "bad_version", ...
[[nodiscard]] const char* to_string(Fault fault) noexcept;
/// The StatusCode a fault counts as where reasons are StatusCodes (CanBus counters):
/// kTruncated for the truncations, kOutOfRange for kBadLength, else kInvalidArgument.
[[nodiscard]] StatusCode status_code(Fault fault) noexcept;

/// What one datagram held.
struct DecodedDatagram {
  std::uint8_t sequence = 0;     ///< seq_no (valid when the fault is none of kTruncatedHeader / kBadVersion / kNotData)
  std::uint16_t count = 0;       ///< frames the header announced
  std::vector<CanFrame> frames;  ///< the good frames before the first fault (no interface, stamps 0)
  Fault fault = Fault::kNone;    ///< the first fault; kNone = the whole datagram was good
  std::string detail;            ///< the fault in words, e.g. "frame 3: classic length 9 above 8"

  /// kOk, or the fault as a Status (status_code(fault), detail).
  [[nodiscard]] Status status() const;
};

/// Decodes one datagram. Never throws; a fault stops decoding and keeps the
/// frames before it. Decoded frames carry only id, flags, length and payload.
[[nodiscard]] DecodedDatagram decode_datagram(std::span<const std::uint8_t> bytes);

/// The encoded size of `frame` [bytes]: id, length, FD flags, payload.
[[nodiscard]] std::size_t encoded_size(const CanFrame& frame) noexcept;

/// Encodes `frames` into DATA datagrams of at most `max_datagram_bytes` each,
/// in order, numbered from `sequence` on (wrapping after 255); `sequence` ends
/// one past the last datagram's number. No frames: no datagram. Errors (nothing
/// encoded, `sequence` unchanged): kInvalidArgument for a frame the format cannot
/// carry (id out of range, remote or error CAN FD frame, error frame marked
/// extended or remote), kOutOfRange for a bad payload length or a frame larger
/// than `max_datagram_bytes` allows.
[[nodiscard]] Result<std::vector<std::vector<std::uint8_t>>> encode_datagrams(
    std::span<const CanFrame> frames, std::uint8_t& sequence,
    std::size_t max_datagram_bytes = kDefaultMaxDatagramBytes);

/// What a Receiver saw. Every field only grows.
struct ReceiverCounters {
  std::uint64_t datagrams = 0;              ///< every datagram decoded
  std::uint64_t empty_datagrams = 0;        ///< count 0 (ignored, not rejected)
  std::uint64_t frames = 0;                 ///< good frames
  std::uint64_t rejected = 0;               ///< datagrams with a fault (the sum of by_fault)
  std::map<Fault, std::uint64_t> by_fault;  ///< rejected datagrams per fault
  std::uint64_t sequence_gaps = 0;          ///< times seq_no skipped ahead
  std::uint64_t lost_datagrams = 0;         ///< datagrams those skips jumped over
  std::uint64_t out_of_order = 0;           ///< seq_no repeated or went back (late or duplicated datagram)
};

/// Decodes the datagrams of one sender in arrival order, counting faults and
/// sequence gaps: a seq_no 2..128 past the last one is a gap (the datagrams in
/// between were lost); the last one again or one up to 127 before it is out of
/// order. Datagrams whose header was not read (truncated, bad version, not
/// DATA) leave the sequence alone. Not thread-safe.
class Receiver {
 public:
  /// Decodes `bytes` and counts what it held.
  [[nodiscard]] DecodedDatagram decode(std::span<const std::uint8_t> bytes);
  [[nodiscard]] const ReceiverCounters& counters() const noexcept { return counters_; }

 private:
  ReceiverCounters counters_;
  bool have_sequence_ = false;
  std::uint8_t last_sequence_ = 0;
};

}  // namespace cooptraj::can::cannelloni
