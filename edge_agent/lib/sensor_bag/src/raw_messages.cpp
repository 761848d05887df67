// Hand-written plain CDR of can_msgs/msg/Frame and cooptraj_msgs/msg/RawBytes.

#include "cooptraj/sensor_bag/raw_messages.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <utility>

namespace cooptraj::sensor_bag {
namespace {

constexpr std::size_t kEncapsulationBytes = 4;
constexpr std::int64_t kNsPerSec = 1'000'000'000;

/// Reads the body (after the encapsulation header); positions are body offsets,
/// which is what CDR alignment is relative to.
class CdrReader {
 public:
  CdrReader(std::span<const std::uint8_t> body, bool little, std::string_view what)
      : body_(body), little_(little), what_(what) {}

  Status u32(std::uint32_t& v, const char* field) {
    if (Status s = align(4, field); !s) return s;
    if (body_.size() - pos_ < 4) return truncated(field);
    const std::uint8_t* p = body_.data() + pos_;
    const auto b = [p](int i) { return static_cast<std::uint32_t>(p[i]); };
    v = little_ ? (b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24))
                : (b(3) | (b(2) << 8) | (b(1) << 16) | (b(0) << 24));
    pos_ += 4;
    return Status::ok();
  }
  Status u8(std::uint8_t& v, const char* field) {
    if (pos_ >= body_.size()) return truncated(field);
    v = body_[pos_++];
    return Status::ok();
  }
  Status boolean(bool& v, const char* field) {
    std::uint8_t b = 0;
    if (Status s = u8(b, field); !s) return s;
    if (b > 1) return invalid(std::string(field) + " is " + std::to_string(b) + ", not a bool");
    v = b == 1;
    return Status::ok();
  }
  Status bytes(std::size_t n, std::span<const std::uint8_t>& out, const char* field) {
    if (n > body_.size() - pos_) {
      return {StatusCode::kTruncated, std::string(what_) + ": " + field + " needs " + std::to_string(n) +
                                          " bytes, " + std::to_string(body_.size() - pos_) + " left"};
    }
    out = body_.subspan(pos_, n);
    pos_ += n;
    return Status::ok();
  }
  Status time(TimestampNs& ns, const char* field) {
    std::uint32_t sec = 0;
    std::uint32_t nanosec = 0;
    if (Status s = u32(sec, field); !s) return s;
    if (Status s = u32(nanosec, field); !s) return s;
    if (nanosec >= kNsPerSec) return invalid(std::string(field) + ".nanosec " + std::to_string(nanosec) + " >= 1e9");
    ns = static_cast<TimestampNs>(static_cast<std::int32_t>(sec)) * kNsPerSec + static_cast<TimestampNs>(nanosec);
    return Status::ok();
  }
  Status string(std::string& out, const char* field) {
    std::uint32_t length = 0;
    if (Status s = u32(length, field); !s) return s;
    std::span<const std::uint8_t> chars;
    if (Status s = bytes(length, chars, field); !s) return s;
    if (length == 0) {  // not valid CDR, but written by some serialisers for ""
      out.clear();
      return Status::ok();
    }
    if (chars.back() != 0) return invalid(std::string(field) + " has no terminating NUL");
    out.assign(reinterpret_cast<const char*>(chars.data()), chars.size() - 1);
    return Status::ok();
  }
  /// uint8[]: a uint32 length, then the bytes.
  Status byte_sequence(std::vector<std::uint8_t>& out, const char* length_field, const char* field) {
    std::uint32_t length = 0;
    std::span<const std::uint8_t> data;
    if (Status s = u32(length, length_field); !s) return s;
    if (Status s = bytes(length, data, field); !s) return s;
    out.assign(data.begin(), data.end());
    return Status::ok();
  }
  Status header(RosHeader& h) {
    if (Status s = time(h.stamp_ns, "header.stamp"); !s) return s;
    return string(h.frame_id, "header.frame_id");
  }

 private:
  Status align(std::size_t n, const char* field) {
    const std::size_t pad = (n - pos_ % n) % n;
    if (body_.size() - pos_ < pad) return truncated(field);
    pos_ += pad;
    return Status::ok();
  }
  Status truncated(const char* field) const {
    return {StatusCode::kTruncated, std::string(what_) + ": truncated at " + field + " (byte " +
                                        std::to_string(pos_ + kEncapsulationBytes) + " of " +
                                        std::to_string(body_.size() + kEncapsulationBytes) + ")"};
  }
  Status invalid(const std::string& why) const { return {StatusCode::kInvalidArgument, std::string(what_) + ": " + why}; }

  std::span<const std::uint8_t> body_;
  bool little_;
  std::string_view what_;
  std::size_t pos_ = 0;
};

/// Checks the encapsulation header; on success `little` says the byte order.
Status read_encapsulation(std::span<const std::uint8_t> bytes, std::string_view what, bool& little) {
  if (bytes.size() < kEncapsulationBytes) {
    return {StatusCode::kTruncated, std::string(what) + ": " + std::to_string(bytes.size()) +
                                        " bytes, shorter than the CDR encapsulation header"};
  }
  if (bytes[0] != 0x00 || bytes[1] > 0x01) {
    return {StatusCode::kInvalidArgument, std::string(what) + ": unknown CDR encapsulation " +
                                              std::to_string(bytes[0]) + " " + std::to_string(bytes[1])};
  }
  little = bytes[1] == 0x01;
  return Status::ok();
}

/// Little-endian CDR writer; alignment relative to the byte after the encapsulation header.
class CdrWriter {
 public:
  CdrWriter() : out_{0x00, 0x01, 0x00, 0x00} {}
  void u32(std::uint32_t v) {
    while ((out_.size() - kEncapsulationBytes) % 4 != 0) out_.push_back(0);
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u8(std::uint8_t v) { out_.push_back(v); }
  void bytes(std::span<const std::uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  /// uint8[]: a uint32 length, then the bytes.
  void byte_sequence(std::span<const std::uint8_t> b) {
    u32(static_cast<std::uint32_t>(b.size()));
    bytes(b);
  }
  void string(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    out_.insert(out_.end(), s.begin(), s.end());
    out_.push_back(0);
  }
  Status header(const RosHeader& h, std::string_view what) {
    TimestampNs sec = h.stamp_ns / kNsPerSec;
    TimestampNs nanosec = h.stamp_ns % kNsPerSec;
    if (nanosec < 0) {
      nanosec += kNsPerSec;
      --sec;
    }
    if (sec < std::numeric_limits<std::int32_t>::min() || sec > std::numeric_limits<std::int32_t>::max()) {
      return {StatusCode::kOutOfRange, std::string(what) + ": stamp " + std::to_string(h.stamp_ns) +
                                           " ns does not fit builtin_interfaces/Time (int32 seconds)"};
    }
    u32(static_cast<std::uint32_t>(static_cast<std::int32_t>(sec)));
    u32(static_cast<std::uint32_t>(nanosec));
    string(h.frame_id);
    return Status::ok();
  }
  std::vector<std::uint8_t> take() { return std::move(out_); }

 private:
  std::vector<std::uint8_t> out_;
};

/// Whether `ns` fits builtin_interfaces/Time (int32 seconds, floor division).
bool fits_ros_time(TimestampNs ns) {
  TimestampNs sec = ns / kNsPerSec;
  if (ns % kNsPerSec < 0) --sec;
  return sec >= std::numeric_limits<std::int32_t>::min() && sec <= std::numeric_limits<std::int32_t>::max();
}

constexpr std::string_view kCanWhat = "can_msgs/Frame";
constexpr std::string_view kRawWhat = "RawBytes";
constexpr std::string_view kImageWhat = "sensor_msgs/CompressedImage";

}  // namespace

Result<std::vector<std::uint8_t>> encode_can_frame_cdr(const CanFrameMessage& message) {
  CdrWriter w;
  if (Status s = w.header(message.header, kCanWhat); !s) return s;
  w.u32(message.id);
  w.u8(message.is_rtr ? 1 : 0);
  w.u8(message.is_extended ? 1 : 0);
  w.u8(message.is_error ? 1 : 0);
  w.u8(message.dlc);
  w.bytes(message.data);
  return w.take();
}

Result<CanFrameMessage> parse_can_frame_cdr(std::span<const std::uint8_t> bytes) {
  bool little = true;
  if (Status s = read_encapsulation(bytes, kCanWhat, little); !s) return s;
  CdrReader r(bytes.subspan(kEncapsulationBytes), little, kCanWhat);
  CanFrameMessage m;
  std::span<const std::uint8_t> data;
  Status s = r.header(m.header);
  if (s) s = r.u32(m.id, "id");
  if (s) s = r.boolean(m.is_rtr, "is_rtr");
  if (s) s = r.boolean(m.is_extended, "is_extended");
  if (s) s = r.boolean(m.is_error, "is_error");
  if (s) s = r.u8(m.dlc, "dlc");
  if (s) s = r.bytes(m.data.size(), data, "data");
  if (!s) return s;
  std::copy(data.begin(), data.end(), m.data.begin());
  return m;
}

Result<std::vector<std::uint8_t>> encode_raw_bytes_cdr(const RawBytesMessage& message) {
  CdrWriter w;
  if (Status s = w.header(message.header, kRawWhat); !s) return s;
  w.byte_sequence(message.data);
  return w.take();
}

Result<RawBytesMessage> parse_raw_bytes_cdr(std::span<const std::uint8_t> bytes) {
  bool little = true;
  if (Status s = read_encapsulation(bytes, kRawWhat, little); !s) return s;
  CdrReader r(bytes.subspan(kEncapsulationBytes), little, kRawWhat);
  RawBytesMessage m;
  Status s = r.header(m.header);
  if (s) s = r.byte_sequence(m.data, "data length", "data");
  if (!s) return s;
  return m;
}

Result<std::vector<std::uint8_t>> encode_compressed_image_cdr(const CompressedImageMessage& message) {
  CdrWriter w;
  if (Status s = w.header(message.header, kImageWhat); !s) return s;
  w.string(message.format);
  w.byte_sequence(message.data);
  return w.take();
}

Result<CompressedImageMessage> parse_compressed_image_cdr(std::span<const std::uint8_t> bytes) {
  bool little = true;
  if (Status s = read_encapsulation(bytes, kImageWhat, little); !s) return s;
  CdrReader r(bytes.subspan(kEncapsulationBytes), little, kImageWhat);
  CompressedImageMessage m;
  Status s = r.header(m.header);
  if (s) s = r.string(m.format, "format");
  if (s) s = r.byte_sequence(m.data, "data length", "data");
  if (!s) return s;
  return m;
}

Result<CanFrameMessage> to_can_frame_message(const can::CanFrame& frame) {
  if (frame.fd) return Status{StatusCode::kInvalidArgument, "CAN FD frame: can_msgs/Frame holds classic frames only"};
  if (frame.len > can::kMaxClassicLen) {
    return Status{StatusCode::kInvalidArgument, "classic CAN frame with " + std::to_string(frame.len) + " bytes"};
  }
  CanFrameMessage m;
  m.header.stamp_ns = frame.sensor_stamp_ns.value_or(frame.receive_stamp_ns);
  m.header.frame_id = frame.interface;
  m.id = frame.id;
  m.is_rtr = frame.remote;
  m.is_extended = frame.extended;
  m.is_error = frame.error;
  m.dlc = frame.len;
  if (!frame.remote) std::copy_n(frame.data.begin(), frame.len, m.data.begin());
  // Check the stamp here so a refusal is a per-frame status, not a write error.
  if (!fits_ros_time(m.header.stamp_ns)) {
    return Status{StatusCode::kOutOfRange, "CAN frame stamp " + std::to_string(m.header.stamp_ns) +
                                               " ns does not fit builtin_interfaces/Time"};
  }
  return m;
}

Result<can::CanFrame> from_can_frame_message(const CanFrameMessage& message, TimestampNs receive_stamp_ns,
                                             TimestampNs sensor_stamp_ns) {
  if (message.dlc > can::kMaxClassicLen) {
    return Status{StatusCode::kOutOfRange, "can_msgs/Frame dlc " + std::to_string(message.dlc) + " > 8"};
  }
  const std::uint32_t max_id = (message.is_extended || message.is_error) ? can::kMaxExtendedId : can::kMaxStandardId;
  if (message.id > max_id) {
    return Status{StatusCode::kOutOfRange, "can_msgs/Frame id " + std::to_string(message.id) + " does not fit " +
                                               (max_id == can::kMaxExtendedId ? "29" : "11") + " bits"};
  }
  can::CanFrame f;
  f.id = message.id;
  f.extended = message.is_extended;
  f.remote = message.is_rtr;
  f.error = message.is_error;
  f.len = message.dlc;
  if (!f.remote) std::copy_n(message.data.begin(), message.dlc, f.data.begin());
  f.interface = message.header.frame_id;
  f.receive_stamp_ns = receive_stamp_ns;
  if (sensor_stamp_ns != 0) f.sensor_stamp_ns = sensor_stamp_ns;
  return f;
}

Result<RawBytesMessage> to_raw_bytes_message(const gnss_io::ByteChunk& chunk) {
  RawBytesMessage m;
  m.header.stamp_ns = chunk.has_receive_time ? chunk.receive_stamp_ns : 0;
  m.header.frame_id = std::to_string(chunk.stream_id);
  m.data = chunk.bytes;
  if (!fits_ros_time(m.header.stamp_ns)) {
    return Status{StatusCode::kOutOfRange, "GNSS chunk stamp " + std::to_string(m.header.stamp_ns) +
                                               " ns does not fit builtin_interfaces/Time"};
  }
  return m;
}

Result<gnss_io::ByteChunk> from_raw_bytes_message(RawBytesMessage message) {
  gnss_io::ByteChunk c;
  const std::string& id = message.header.frame_id;
  if (!id.empty()) {
    const char* end = id.data() + id.size();
    const auto [ptr, ec] = std::from_chars(id.data(), end, c.stream_id);
    if (ec != std::errc() || ptr != end) {
      return Status{StatusCode::kInvalidArgument, "RawBytes frame_id '" + id + "' is not a decimal stream id"};
    }
  }
  c.has_receive_time = message.header.stamp_ns != 0;
  c.receive_stamp_ns = message.header.stamp_ns;
  c.bytes = std::move(message.data);
  return c;
}

}  // namespace cooptraj::sensor_bag
