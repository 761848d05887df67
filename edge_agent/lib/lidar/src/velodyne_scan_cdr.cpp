// Hand-written CDR (XCDR1) reader for velodyne_msgs/msg/VelodyneScan.

#include "cooptraj/lidar/velodyne_scan_cdr.hpp"

#include <cstring>

namespace cooptraj::lidar {
namespace {

constexpr std::size_t kPacketBytes = 1206;

class CdrReader {
 public:
  CdrReader(std::span<const std::uint8_t> body, bool little) : body_(body), little_(little) {}

  bool align(std::size_t n) {
    const std::size_t pad = (n - pos_ % n) % n;
    if (pos_ + pad > body_.size()) return false;
    pos_ += pad;
    return true;
  }
  bool u32(std::uint32_t& v) {
    if (!align(4) || pos_ + 4 > body_.size()) return false;
    const std::uint8_t* p = body_.data() + pos_;
    v = little_ ? (static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                   (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24))
                : (static_cast<std::uint32_t>(p[3]) | (static_cast<std::uint32_t>(p[2]) << 8) |
                   (static_cast<std::uint32_t>(p[1]) << 16) | (static_cast<std::uint32_t>(p[0]) << 24));
    pos_ += 4;
    return true;
  }
  bool time(TimestampNs& ns) {
    std::uint32_t sec = 0;
    std::uint32_t nsec = 0;
    if (!u32(sec) || !u32(nsec)) return false;
    ns = static_cast<TimestampNs>(static_cast<std::int32_t>(sec)) * 1'000'000'000 + static_cast<TimestampNs>(nsec);
    return true;
  }
  bool bytes(std::size_t n, const std::uint8_t*& p) {
    if (n > body_.size() - pos_) return false;
    p = body_.data() + pos_;
    pos_ += n;
    return true;
  }
  [[nodiscard]] std::size_t remaining() const { return body_.size() - pos_; }

 private:
  std::span<const std::uint8_t> body_;
  bool little_;
  std::size_t pos_ = 0;
};

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  while ((out.size() - 4) % 4 != 0) out.push_back(0);
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

void put_time(std::vector<std::uint8_t>& out, TimestampNs ns) {
  TimestampNs sec = ns / 1'000'000'000;
  TimestampNs nsec = ns % 1'000'000'000;
  if (nsec < 0) {
    nsec += 1'000'000'000;
    --sec;
  }
  put_u32(out, static_cast<std::uint32_t>(static_cast<std::int32_t>(sec)));
  put_u32(out, static_cast<std::uint32_t>(nsec));
}

}  // namespace

Result<VelodyneScanMessage> parse_velodyne_scan_cdr(std::span<const std::uint8_t> bytes) {
  if (bytes.size() < 4) return Status(StatusCode::kTruncated, "VelodyneScan: no CDR header");
  bool little = false;
  if (bytes[0] == 0x00 && (bytes[1] == 0x01 || bytes[1] == 0x03)) little = true;        // CDR_LE / PL_CDR_LE
  else if (bytes[0] == 0x00 && (bytes[1] == 0x00 || bytes[1] == 0x02)) little = false;  // CDR_BE / PL_CDR_BE
  else return Status(StatusCode::kInvalidArgument, "VelodyneScan: unknown CDR encapsulation");
  CdrReader r(bytes.subspan(4), little);
  VelodyneScanMessage msg;
  std::uint32_t frame_len = 0;
  const std::uint8_t* frame = nullptr;
  if (!r.time(msg.header_stamp_ns) || !r.u32(frame_len)) return Status(StatusCode::kTruncated, "VelodyneScan: header truncated");
  if (!r.bytes(frame_len, frame)) return Status(StatusCode::kTruncated, "VelodyneScan: frame_id truncated");
  if (frame_len > 0) {
    // CDR strings carry their terminating NUL in the length.
    std::size_t n = frame_len;
    if (frame[n - 1] == 0) --n;
    msg.frame_id.assign(reinterpret_cast<const char*>(frame), n);
  }
  std::uint32_t count = 0;
  if (!r.u32(count)) return Status(StatusCode::kTruncated, "VelodyneScan: packet count truncated");
  // Each packet needs at least 8 + 1206 bytes: reject impossible counts before allocating.
  if (count > r.remaining() / (8 + kPacketBytes)) {
    return Status(StatusCode::kTruncated, "VelodyneScan: " + std::to_string(count) + " packets do not fit in " +
                                              std::to_string(r.remaining()) + " bytes");
  }
  msg.packets.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    VelodyneScanPacket pkt;
    const std::uint8_t* data = nullptr;
    if (!r.time(pkt.stamp_ns) || !r.bytes(kPacketBytes, data)) {
      return Status(StatusCode::kTruncated, "VelodyneScan: packet " + std::to_string(i) + " truncated");
    }
    pkt.data.assign(data, data + kPacketBytes);
    msg.packets.push_back(std::move(pkt));
  }
  return msg;
}

std::vector<std::uint8_t> encode_velodyne_scan_cdr(const VelodyneScanMessage& message) {
  std::vector<std::uint8_t> out = {0x00, 0x01, 0x00, 0x00};
  put_time(out, message.header_stamp_ns);
  put_u32(out, static_cast<std::uint32_t>(message.frame_id.size() + 1));
  out.insert(out.end(), message.frame_id.begin(), message.frame_id.end());
  out.push_back(0);
  put_u32(out, static_cast<std::uint32_t>(message.packets.size()));
  for (const auto& p : message.packets) {
    put_time(out, p.stamp_ns);
    std::vector<std::uint8_t> data = p.data;
    data.resize(kPacketBytes, 0);
    out.insert(out.end(), data.begin(), data.end());
  }
  return out;
}

}  // namespace cooptraj::lidar
