// Classic pcap writer with Ethernet II / IPv4 / UDP framing.

#include "cooptraj/capture/pcap_writer.hpp"

#include <cstring>
#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::capture {
namespace {

constexpr std::uint32_t kMagicMicro = 0xA1B2C3D4;
constexpr std::uint32_t kMagicNano = 0xA1B23C4D;
constexpr std::uint32_t kLinkTypeEthernet = 1;
constexpr std::size_t kEthernetBytes = 14;
constexpr std::size_t kIpv4Bytes = 20;
constexpr std::size_t kUdpBytes = 8;
constexpr std::uint8_t kProtocolUdp = 17;

void le16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void be16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}

/// Ones' complement sum of big-endian 16-bit words (odd tail padded with 0).
std::uint32_t ones_sum(std::span<const std::uint8_t> bytes, std::uint32_t sum) noexcept {
  std::size_t i = 0;
  for (; i + 1 < bytes.size(); i += 2) sum += static_cast<std::uint32_t>((bytes[i] << 8) | bytes[i + 1]);
  if (i < bytes.size()) sum += static_cast<std::uint32_t>(bytes[i] << 8);
  while ((sum >> 16) != 0) sum = (sum & 0xFFFF) + (sum >> 16);
  return sum;
}

}  // namespace

std::uint16_t internet_checksum(std::span<const std::uint8_t> bytes) noexcept {
  return static_cast<std::uint16_t>(~ones_sum(bytes, 0) & 0xFFFF);
}

void build_udp_frame(const UdpFlow& flow, std::span<const std::uint8_t> payload, std::uint16_t ip_identification,
                     bool udp_checksum, std::vector<std::uint8_t>& frame) {
  const std::size_t udp_length = kUdpBytes + payload.size();
  const std::size_t ip_length = kIpv4Bytes + udp_length;
  frame.assign(kEthernetBytes + ip_length, 0);
  std::uint8_t* eth = frame.data();
  std::memcpy(eth, flow.destination.mac.data(), 6);
  std::memcpy(eth + 6, flow.source.mac.data(), 6);
  be16(eth + 12, 0x0800);

  std::uint8_t* ip = eth + kEthernetBytes;
  ip[0] = 0x45;  // version 4, 5 words
  ip[1] = 0;     // DSCP / ECN
  be16(ip + 2, static_cast<std::uint16_t>(ip_length));
  be16(ip + 4, ip_identification);
  be16(ip + 6, 0x4000);  // don't fragment
  ip[8] = flow.ttl;
  ip[9] = kProtocolUdp;
  std::memcpy(ip + 12, flow.source.ip.data(), 4);
  std::memcpy(ip + 16, flow.destination.ip.data(), 4);
  be16(ip + 10, internet_checksum({ip, kIpv4Bytes}));

  std::uint8_t* udp = ip + kIpv4Bytes;
  be16(udp, flow.source.port);
  be16(udp + 2, flow.destination.port);
  be16(udp + 4, static_cast<std::uint16_t>(udp_length));
  if (!payload.empty()) std::memcpy(udp + kUdpBytes, payload.data(), payload.size());
  if (udp_checksum) {
    // Pseudo header: source, destination, zero, protocol, UDP length.
    std::array<std::uint8_t, 12> pseudo{};
    std::memcpy(pseudo.data(), flow.source.ip.data(), 4);
    std::memcpy(pseudo.data() + 4, flow.destination.ip.data(), 4);
    pseudo[9] = kProtocolUdp;
    be16(pseudo.data() + 10, static_cast<std::uint16_t>(udp_length));
    const std::uint32_t sum = ones_sum({udp, udp_length}, ones_sum(pseudo, 0));
    std::uint16_t checksum = static_cast<std::uint16_t>(~sum & 0xFFFF);
    if (checksum == 0) checksum = 0xFFFF;  // 0 means "no checksum" (RFC 768)
    be16(udp + 6, checksum);
  }
}

PcapWriter::PcapWriter(std::ostream& out, const PcapWriterConfig& config) : config_(config), out_(&out) {
  write_header();
  if (!*out_) throw IoError("pcap writer: the output stream refused the file header");
}

PcapWriter::PcapWriter(const std::filesystem::path& path, const PcapWriterConfig& config)
    : config_(config), file_(std::make_unique<std::ofstream>(path, std::ios::binary | std::ios::trunc)) {
  if (!*file_) throw IoError("pcap writer: cannot create " + path.string());
  out_ = file_.get();
  write_header();
  if (!*out_) throw IoError("pcap writer: cannot write the header of " + path.string());
}

void PcapWriter::write_header() {
  std::array<std::uint8_t, 24> h{};
  le32(h.data(), config_.resolution == PcapTimeResolution::kNanosecond ? kMagicNano : kMagicMicro);
  le16(h.data() + 4, 2);  // version 2.4
  le16(h.data() + 6, 4);
  // thiszone and sigfigs stay 0.
  le32(h.data() + 16, config_.snap_length);
  le32(h.data() + 20, kLinkTypeEthernet);
  out_->write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
  out_->flush();
  stats_.bytes += h.size();
}

Status PcapWriter::write_udp(TimestampNs stamp_ns, std::span<const std::uint8_t> payload) {
  return write_udp(stamp_ns, payload, config_.flow);
}

Status PcapWriter::write_udp(TimestampNs stamp_ns, std::span<const std::uint8_t> payload, const UdpFlow& flow) {
  if (payload.size() > kMaxUdpPayloadBytes) {
    ++stats_.refused;
    return {StatusCode::kInvalidArgument, "udp payload of " + std::to_string(payload.size()) + " bytes exceeds 65507"};
  }
  build_udp_frame(flow, payload, ip_identification_, config_.udp_checksum, scratch_);
  Status s = write_frame(stamp_ns, scratch_);
  if (s) ++ip_identification_;
  return s;
}

Status PcapWriter::write_frame(TimestampNs stamp_ns, std::span<const std::uint8_t> frame) {
  if (stamp_ns < 0) {
    ++stats_.refused;
    return {StatusCode::kOutOfRange, "pcap record time before 1970"};
  }
  if (frame.size() > config_.snap_length) {
    ++stats_.refused;
    return {StatusCode::kInvalidArgument, "frame of " + std::to_string(frame.size()) +
                                              " bytes exceeds the snap length " + std::to_string(config_.snap_length)};
  }
  const bool nano = config_.resolution == PcapTimeResolution::kNanosecond;
  const std::int64_t seconds = stamp_ns / kNsPerSecond;
  const std::int64_t fraction = stamp_ns % kNsPerSecond;
  if (seconds > 0xFFFFFFFFLL) {
    ++stats_.refused;
    return {StatusCode::kOutOfRange, "pcap record time after 2106"};
  }
  std::array<std::uint8_t, 16> h{};
  le32(h.data(), static_cast<std::uint32_t>(seconds));
  le32(h.data() + 4, static_cast<std::uint32_t>(nano ? fraction : fraction / 1000));
  le32(h.data() + 8, static_cast<std::uint32_t>(frame.size()));
  le32(h.data() + 12, static_cast<std::uint32_t>(frame.size()));
  out_->write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
  out_->write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
  if (config_.flush_every_record) out_->flush();
  if (!*out_) {
    ++stats_.errors;
    return {StatusCode::kIoError, "pcap writer: the output stream failed"};
  }
  ++stats_.records;
  stats_.bytes += h.size() + frame.size();
  return Status::ok();
}

Status PcapWriter::flush() {
  out_->flush();
  if (!*out_) {
    ++stats_.errors;
    return {StatusCode::kIoError, "pcap writer: flush failed"};
  }
  return Status::ok();
}

}  // namespace cooptraj::capture
