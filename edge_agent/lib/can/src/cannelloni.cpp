#include "cooptraj/can/cannelloni.hpp"

#include <algorithm>
#include <limits>

namespace cooptraj::can::cannelloni {
namespace {

// Linux's can_id flag bits, as cannelloni puts them on the wire.
constexpr std::uint32_t kEffFlag = 0x80000000U;
constexpr std::uint32_t kRtrFlag = 0x40000000U;
constexpr std::uint32_t kErrFlag = 0x20000000U;
constexpr std::uint8_t kFdLenFlag = 0x80;
constexpr std::uint8_t kLenMask = 0x7F;

std::uint32_t read_u32(std::span<const std::uint8_t> b, std::size_t at) noexcept {
  return (static_cast<std::uint32_t>(b[at]) << 24U) | (static_cast<std::uint32_t>(b[at + 1]) << 16U) |
         (static_cast<std::uint32_t>(b[at + 2]) << 8U) | static_cast<std::uint32_t>(b[at + 3]);
}

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 24U));
  out.push_back(static_cast<std::uint8_t>(v >> 16U));
  out.push_back(static_cast<std::uint8_t>(v >> 8U));
  out.push_back(static_cast<std::uint8_t>(v));
}

void put_header(std::vector<std::uint8_t>& out, std::uint8_t sequence, std::uint16_t count) {
  out[0] = kVersion;
  out[1] = static_cast<std::uint8_t>(OpCode::kData);
  out[2] = sequence;
  out[3] = static_cast<std::uint8_t>(count >> 8U);
  out[4] = static_cast<std::uint8_t>(count);
}

/// Why `frame` cannot be encoded, or ok.
Status check_encodable(const CanFrame& frame) {
  const std::uint32_t max_id = frame.extended || frame.error ? kMaxExtendedId : kMaxStandardId;
  if (frame.id > max_id) return {StatusCode::kInvalidArgument, "id " + std::to_string(frame.id) + " out of range"};
  if (frame.fd && (frame.remote || frame.error)) {
    return {StatusCode::kInvalidArgument, "a CAN FD frame cannot be a remote or error frame"};
  }
  if (frame.error && (frame.extended || frame.remote)) {
    return {StatusCode::kInvalidArgument, "an error frame cannot be extended or remote"};
  }
  if (frame.fd ? !is_valid_fd_len(frame.len) : frame.len > kMaxClassicLen) {
    return {StatusCode::kOutOfRange, "payload length " + std::to_string(frame.len) + " not valid"};
  }
  return Status::ok();
}

}  // namespace

const char* to_string(Fault fault) noexcept {
  switch (fault) {
    case Fault::kNone: return "none";
    case Fault::kTruncatedHeader: return "truncated_header";
    case Fault::kBadVersion: return "bad_version";
    case Fault::kNotData: return "not_data";
    case Fault::kTruncatedFrame: return "truncated_frame";
    case Fault::kBadLength: return "bad_length";
    case Fault::kBadId: return "bad_id";
    case Fault::kTrailingBytes: return "trailing_bytes";
  }
  return "unknown";
}

StatusCode status_code(Fault fault) noexcept {
  switch (fault) {
    case Fault::kNone: return StatusCode::kOk;
    case Fault::kTruncatedHeader:
    case Fault::kTruncatedFrame: return StatusCode::kTruncated;
    case Fault::kBadLength: return StatusCode::kOutOfRange;
    case Fault::kBadVersion:
    case Fault::kNotData:
    case Fault::kBadId:
    case Fault::kTrailingBytes: break;
  }
  return StatusCode::kInvalidArgument;
}

Status DecodedDatagram::status() const {
  if (fault == Fault::kNone) return Status::ok();
  return {status_code(fault), "cannelloni " + std::string(to_string(fault)) + ": " + detail};
}

DecodedDatagram decode_datagram(std::span<const std::uint8_t> bytes) {
  DecodedDatagram d;
  const auto fail = [&d](Fault fault, std::string detail) {
    d.fault = fault;
    d.detail = std::move(detail);
    return std::move(d);
  };
  if (bytes.size() < kHeaderBytes) {
    return fail(Fault::kTruncatedHeader, std::to_string(bytes.size()) + " bytes, the header has 5");
  }
  if (bytes[0] != kVersion) return fail(Fault::kBadVersion, "version " + std::to_string(bytes[0]) + ", expected 2");
  if (bytes[1] != static_cast<std::uint8_t>(OpCode::kData)) {
    return fail(Fault::kNotData, "op code " + std::to_string(bytes[1]) + ", expected DATA (0)");
  }
  d.sequence = bytes[2];
  d.count = static_cast<std::uint16_t>((bytes[3] << 8U) | bytes[4]);
  d.frames.reserve(std::min<std::size_t>(d.count, bytes.size() / 5));
  std::size_t at = kHeaderBytes;
  for (std::size_t i = 0; i < d.count; ++i) {
    const auto frame_fail = [&](Fault fault, const std::string& what) {
      return fail(fault, "frame " + std::to_string(i) + ": " + what);
    };
    if (bytes.size() < at + 5) return frame_fail(Fault::kTruncatedFrame, "datagram ends in its id or length");
    const std::uint32_t raw_id = read_u32(bytes, at);
    const std::uint8_t len_byte = bytes[at + 4];
    at += 5;
    CanFrame f;
    f.fd = (len_byte & kFdLenFlag) != 0;
    f.error = (raw_id & kErrFlag) != 0;
    // As Linux reads it: an error frame's EFF / RTR bits carry no meaning.
    f.extended = !f.error && (raw_id & kEffFlag) != 0;
    f.remote = !f.error && (raw_id & kRtrFlag) != 0;
    f.id = raw_id & kMaxExtendedId;
    if (!f.extended && !f.error && f.id > kMaxStandardId) return frame_fail(Fault::kBadId, "standard id above 0x7FF");
    if (f.fd && (f.remote || f.error)) return frame_fail(Fault::kBadId, "CAN FD frame marked remote or error");
    const std::size_t len = len_byte & kLenMask;
    if (f.fd ? !is_valid_fd_len(len) : len > kMaxClassicLen) {
      return frame_fail(Fault::kBadLength, (f.fd ? "CAN FD length " : "classic length ") + std::to_string(len));
    }
    f.len = static_cast<std::uint8_t>(len);
    if (f.fd) {
      if (bytes.size() < at + 1) return frame_fail(Fault::kTruncatedFrame, "datagram ends before the FD flags");
      f.fd_flags = bytes[at++] & (kFdFlagBrs | kFdFlagEsi);
    }
    if (!f.remote) {
      if (bytes.size() < at + len) return frame_fail(Fault::kTruncatedFrame, "datagram ends in the payload");
      std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(at), len, f.data.begin());
      at += len;
    }
    d.frames.push_back(std::move(f));
  }
  if (at != bytes.size()) {
    return fail(Fault::kTrailingBytes, std::to_string(bytes.size() - at) + " bytes after the last frame");
  }
  return d;
}

std::size_t encoded_size(const CanFrame& frame) noexcept {
  return 5 + (frame.fd ? 1 : 0) + (frame.remote ? 0 : frame.len);
}

Result<std::vector<std::vector<std::uint8_t>>> encode_datagrams(std::span<const CanFrame> frames,
                                                                std::uint8_t& sequence,
                                                                std::size_t max_datagram_bytes) {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (Status s = check_encodable(frames[i]); !s) {
      return Status{s.code(), "frame " + std::to_string(i) + ": " + s.message()};
    }
    if (kHeaderBytes + encoded_size(frames[i]) > max_datagram_bytes) {
      return Status{StatusCode::kOutOfRange, "frame " + std::to_string(i) + " does not fit a datagram of " +
                                                 std::to_string(max_datagram_bytes) + " bytes"};
    }
  }
  std::vector<std::vector<std::uint8_t>> datagrams;
  std::uint8_t next = sequence;
  std::vector<std::uint8_t> current;
  std::uint16_t count = 0;
  const auto close = [&] {
    put_header(current, next++, count);
    datagrams.push_back(std::move(current));
    current.clear();
    count = 0;
  };
  for (const CanFrame& f : frames) {
    if (count > 0 &&
        (current.size() + encoded_size(f) > max_datagram_bytes || count == std::numeric_limits<std::uint16_t>::max())) {
      close();
    }
    if (count == 0) current.assign(kHeaderBytes, 0);
    std::uint32_t raw_id = f.id;
    if (f.extended) raw_id |= kEffFlag;
    if (f.remote) raw_id |= kRtrFlag;
    if (f.error) raw_id |= kErrFlag;
    put_u32(current, raw_id);
    current.push_back(static_cast<std::uint8_t>(f.len | (f.fd ? kFdLenFlag : 0)));
    if (f.fd) current.push_back(f.fd_flags & (kFdFlagBrs | kFdFlagEsi));
    if (!f.remote) current.insert(current.end(), f.data.begin(), f.data.begin() + f.len);
    ++count;
  }
  if (count > 0) close();
  sequence = next;
  return datagrams;
}

DecodedDatagram Receiver::decode(std::span<const std::uint8_t> bytes) {
  DecodedDatagram d = decode_datagram(bytes);
  ++counters_.datagrams;
  counters_.frames += d.frames.size();
  if (d.fault != Fault::kNone) {
    ++counters_.rejected;
    ++counters_.by_fault[d.fault];
  } else if (d.count == 0) {
    ++counters_.empty_datagrams;
  }
  // Only a DATA header's seq_no is the sender's sequence.
  const bool header_read =
      d.fault != Fault::kTruncatedHeader && d.fault != Fault::kBadVersion && d.fault != Fault::kNotData;
  if (!header_read) return d;
  if (have_sequence_) {
    const auto ahead = static_cast<std::uint8_t>(d.sequence - last_sequence_);  // 1 = the next one
    if (ahead == 0 || ahead > 128) {
      ++counters_.out_of_order;
      return d;  // the sequence goes on from the newest datagram
    }
    if (ahead > 1) {
      ++counters_.sequence_gaps;
      counters_.lost_datagrams += ahead - 1U;
    }
  }
  have_sequence_ = true;
  last_sequence_ = d.sequence;
  return d;
}

}  // namespace cooptraj::can::cannelloni
