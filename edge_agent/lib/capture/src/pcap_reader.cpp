#include "cooptraj/capture/pcap_reader.hpp"

#include <pcap/pcap.h>

#include <cstring>

#include "cooptraj/common/error.hpp"

namespace cooptraj::capture {
namespace {

constexpr int kDltEthernet = 1;
constexpr int kDltRawA = 12;
constexpr int kDltRawB = 14;
constexpr int kDltRaw = 101;
constexpr int kDltLinuxSll = 113;
constexpr int kDltIpv4 = 228;
constexpr int kDltLinuxSll2 = 276;

constexpr std::uint16_t kEtherTypeIpv4 = 0x0800;
constexpr std::uint16_t kEtherTypeVlan = 0x8100;
constexpr std::uint16_t kEtherTypeQinQ = 0x88A8;
constexpr std::uint8_t kProtocolTcp = 6;
constexpr std::uint8_t kProtocolUdp = 17;

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return (static_cast<std::uint32_t>(p[0]) << 24) | (static_cast<std::uint32_t>(p[1]) << 16) |
         (static_cast<std::uint32_t>(p[2]) << 8) | p[3];
}

/// Offset of the IPv4 header in a frame, or nullopt (counted) when it carries none.
std::optional<std::size_t> ipv4_offset(int link_type, const std::uint8_t* data, std::size_t size,
                                       CaptureStats& stats) {
  switch (link_type) {
    case kDltEthernet: {
      std::size_t offset = 12;
      if (size < offset + 2) break;
      std::uint16_t ether_type = be16(data + offset);
      offset += 2;
      while (ether_type == kEtherTypeVlan || ether_type == kEtherTypeQinQ) {
        if (size < offset + 4) {
          ++stats.truncated;
          return std::nullopt;
        }
        ether_type = be16(data + offset + 2);
        offset += 4;
      }
      if (ether_type != kEtherTypeIpv4) {
        ++stats.skipped_non_ip;
        return std::nullopt;
      }
      return offset;
    }
    case kDltLinuxSll:
      if (size < 16) break;
      if (be16(data + 14) != kEtherTypeIpv4) {
        ++stats.skipped_non_ip;
        return std::nullopt;
      }
      return 16;
    case kDltLinuxSll2:
      if (size < 20) break;
      if (be16(data) != kEtherTypeIpv4) {
        ++stats.skipped_non_ip;
        return std::nullopt;
      }
      return 20;
    case kDltRaw:
    case kDltRawA:
    case kDltRawB:
    case kDltIpv4:
      return 0;
    default:
      ++stats.skipped_non_ip;
      return std::nullopt;
  }
  ++stats.truncated;
  return std::nullopt;
}

}  // namespace

std::optional<CapturedPacket> parse_frame(int link_type, const std::uint8_t* data, std::size_t size,
                                          TimestampNs stamp_ns, CaptureStats& stats) {
  const auto ip = ipv4_offset(link_type, data, size, stats);
  if (!ip) return std::nullopt;
  const std::uint8_t* p = data + *ip;
  const std::size_t available = size - *ip;
  if (available < 20) {
    ++stats.truncated;
    return std::nullopt;
  }
  if ((p[0] >> 4) != 4) {
    ++stats.skipped_non_ip;
    return std::nullopt;
  }
  const std::size_t header_length = static_cast<std::size_t>(p[0] & 0x0F) * 4;
  std::size_t total_length = be16(p + 2);
  if (header_length < 20 || header_length > available) {
    ++stats.truncated;
    return std::nullopt;
  }
  if (total_length < header_length || total_length > available) {
    // Some sensors get this wrong (old VLP-16 firmware sends position packets
    // claiming 1234 bytes); trust the captured bytes and the UDP/TCP lengths.
    ++stats.ip_length_mismatch;
    total_length = available;
  }
  const std::uint16_t flags_fragment = be16(p + 6);
  const bool more_fragments = (flags_fragment & 0x2000) != 0;
  const std::uint16_t fragment_offset = flags_fragment & 0x1FFF;
  if (more_fragments || fragment_offset != 0) {
    ++stats.skipped_fragment;
    return std::nullopt;
  }
  CapturedPacket packet;
  packet.stamp_ns = stamp_ns;
  std::memcpy(packet.source_ip.data(), p + 12, 4);
  std::memcpy(packet.destination_ip.data(), p + 16, 4);
  const std::uint8_t* l4 = p + header_length;
  const std::size_t l4_size = total_length - header_length;
  if (p[9] == kProtocolUdp) {
    if (l4_size < 8) {
      ++stats.truncated;
      return std::nullopt;
    }
    const std::size_t udp_length = be16(l4 + 4);
    if (udp_length < 8 || udp_length > l4_size) {
      ++stats.truncated;
      return std::nullopt;
    }
    packet.transport = Transport::kUdp;
    packet.source_port = be16(l4);
    packet.destination_port = be16(l4 + 2);
    packet.payload.assign(l4 + 8, l4 + udp_length);
    ++stats.udp;
    return packet;
  }
  if (p[9] == kProtocolTcp) {
    if (l4_size < 20) {
      ++stats.truncated;
      return std::nullopt;
    }
    const std::size_t data_offset = static_cast<std::size_t>(l4[12] >> 4) * 4;
    if (data_offset < 20 || data_offset > l4_size) {
      ++stats.truncated;
      return std::nullopt;
    }
    packet.transport = Transport::kTcp;
    packet.source_port = be16(l4);
    packet.destination_port = be16(l4 + 2);
    packet.tcp_sequence = be32(l4 + 4);
    packet.payload.assign(l4 + data_offset, l4 + l4_size);
    ++stats.tcp;
    return packet;
  }
  ++stats.skipped_other_protocol;
  return std::nullopt;
}

struct PcapReader::Handle {
  pcap_t* pcap = nullptr;
  int link_type = 0;
  bool nanosecond = false;
  ~Handle() {
    if (pcap != nullptr) pcap_close(pcap);
  }
};

PcapReader::PcapReader(const std::filesystem::path& path, CaptureFilter filter)
    : path_(path), filter_(filter), handle_(std::make_unique<Handle>()) {
  char error[PCAP_ERRBUF_SIZE] = {};
  // Ask for nanosecond stamps; libpcap scales microsecond files up.
  handle_->pcap = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, error);
  if (handle_->pcap == nullptr) {
    throw IoError("cannot read capture '" + path.string() + "': " + error);
  }
  handle_->nanosecond = pcap_get_tstamp_precision(handle_->pcap) == PCAP_TSTAMP_PRECISION_NANO;
  handle_->link_type = pcap_datalink(handle_->pcap);
}

PcapReader::~PcapReader() = default;

std::optional<CapturedPacket> PcapReader::next() {
  if (!status_.is_ok()) return std::nullopt;
  for (;;) {
    pcap_pkthdr* header = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(handle_->pcap, &header, &data);
    if (rc == PCAP_ERROR_BREAK) return std::nullopt;  // end of file
    if (rc != 1) {
      status_ = Status(StatusCode::kTruncated,
                       path_.string() + ": " + (rc == PCAP_ERROR ? pcap_geterr(handle_->pcap) : "read error"));
      return std::nullopt;
    }
    ++stats_.frames;
    const TimestampNs fraction = handle_->nanosecond ? header->ts.tv_usec : header->ts.tv_usec * 1000LL;
    const TimestampNs stamp_ns = static_cast<TimestampNs>(header->ts.tv_sec) * kNsPerSecond + fraction;
    if (header->caplen < header->len) ++stats_.truncated;  // snap length cut it; parse what is there
    auto packet = parse_frame(handle_->link_type, data, header->caplen, stamp_ns, stats_);
    if (!packet) continue;
    if (!filter_.any_transport && packet->transport != filter_.transport) continue;
    if (filter_.port != 0 && packet->source_port != filter_.port && packet->destination_port != filter_.port) {
      continue;
    }
    return packet;
  }
}

}  // namespace cooptraj::capture
