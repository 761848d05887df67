#include "cooptraj/capture/pcap_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cooptraj/common/error.hpp"
#include "cooptraj/log/logging.hpp"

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

// ---------------------------------------------------------------------------
// The record reader. Classic pcap (https://datatracker.ietf.org/doc/draft-ietf-opsawg-pcap/):
// a 24-byte file header (magic, version, thiszone, sigfigs, snaplen, link type), then records of a
// 16-byte header (seconds, micro- or nanoseconds, captured length, original length) and the frame.
// pcapng (draft-ietf-opsawg-pcapng): blocks of type, total length, body, total length again; the
// section header's byte-order magic says the endianness, interface descriptions give link type,
// snap length and time resolution, enhanced / simple / obsolete packet blocks carry the frames.
// A damaged header is not the end: the reader scans forward for the next header that is plausible
// and followed by another plausible one (or the end of the file), counts what it passed over and
// goes on.

namespace {

constexpr std::uint32_t kPcapMagicMicro = 0xA1B2C3D4;
constexpr std::uint32_t kPcapMagicNano = 0xA1B23C4D;
constexpr std::uint32_t kBlockSectionHeader = 0x0A0D0D0A;
constexpr std::uint32_t kBlockInterface = 1;
constexpr std::uint32_t kBlockObsoletePacket = 2;
constexpr std::uint32_t kBlockSimplePacket = 3;
constexpr std::uint32_t kBlockNameResolution = 4;
constexpr std::uint32_t kBlockInterfaceStatistics = 5;
constexpr std::uint32_t kBlockEnhancedPacket = 6;
constexpr std::uint32_t kBlockSystemdJournal = 9;
constexpr std::uint32_t kBlockDecryptionSecrets = 10;
constexpr std::uint32_t kBlockCustom = 0x00000BAD;
constexpr std::uint32_t kBlockCustomNoCopy = 0x40000BAD;
constexpr std::uint32_t kByteOrderMagic = 0x1A2B3C4D;

/// Largest frame a record may hold when the file's snap length says more (or 0): libpcap's own cap.
constexpr std::uint32_t kMaxFrameBytes = 262144;
/// Largest pcapng block accepted (a packet block holds at most one frame plus options).
constexpr std::uint32_t kMaxBlockBytes = 16U * 1024U * 1024U;
/// A record stamped further than this from the last good one has a damaged header (unless the
/// record after it agrees with it: then the capture really jumps).
constexpr TimestampNs kMaxStampStepNs = 24LL * 3600 * kNsPerSecond;

std::uint32_t load32(const std::uint8_t* p, bool swap) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return swap ? __builtin_bswap32(v) : v;
}
std::uint16_t load16(const std::uint8_t* p, bool swap) {
  std::uint16_t v = 0;
  std::memcpy(&v, p, 2);
  return swap ? __builtin_bswap16(v) : v;
}

/// A read window over a file: bytes from `offset()` on, refilled as needed.
class FileWindow {
 public:
  explicit FileWindow(std::FILE* file) : file_(file) {}
  /// Makes `n` bytes from the current position available; false (with fewer) at the end of the file.
  bool ensure(std::size_t n) {
    while (buffer_.size() - position_ < n && !eof_) {
      if (position_ > 0 && position_ >= buffer_.size() / 2) {
        buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(position_));
        position_ = 0;
      }
      // Reads of 64 KiB at least (the bytes are zeroed before fread fills
      // them: a larger floor costs a small file more than its reading).
      const std::size_t want = std::max<std::size_t>(n - (buffer_.size() - position_), 1U << 16);
      const std::size_t old = buffer_.size();
      buffer_.resize(old + want);
      const std::size_t got = std::fread(buffer_.data() + old, 1, want, file_);
      buffer_.resize(old + got);
      if (got < want) {
        eof_ = true;
        error_ = std::ferror(file_) != 0;
      }
    }
    return buffer_.size() - position_ >= n;
  }
  [[nodiscard]] std::size_t available() const noexcept { return buffer_.size() - position_; }
  [[nodiscard]] const std::uint8_t* data() const noexcept { return buffer_.data() + position_; }
  void consume(std::size_t n) {
    position_ += n;
    offset_ += n;
  }
  /// File offset of data()[0].
  [[nodiscard]] std::uint64_t offset() const noexcept { return offset_; }
  [[nodiscard]] bool read_error() const noexcept { return error_; }

 private:
  std::FILE* file_;
  std::vector<std::uint8_t> buffer_;
  std::size_t position_ = 0;
  std::uint64_t offset_ = 0;
  bool eof_ = false;
  bool error_ = false;
};

/// One pcapng interface (from its description block).
struct Interface {
  int link_type = 0;
  std::uint32_t snap_length = 0;
  bool resolution_power_of_two = false;
  std::uint8_t resolution_exponent = 6;  ///< ticks of 10^-e s (or 2^-e s)
  std::int64_t offset_s = 0;             ///< if_tsoffset
};

/// A pcapng stamp in ns. Computed in long double (exact to 64 bits): a damaged or hostile block's ticks,
/// resolution or offset may lie far beyond int64 nanoseconds, which is then clamped to +-2^62 ns, so
/// that differences of two stamps still fit.
TimestampNs ticks_to_ns(std::uint64_t ticks, const Interface& i) {
  long double ns = 0;
  if (i.resolution_power_of_two) {
    ns = std::ldexp(static_cast<long double>(ticks) * 1e9L, -i.resolution_exponent);
  } else if (i.resolution_exponent <= 9) {
    ns = static_cast<long double>(ticks) * std::pow(10.0L, 9 - i.resolution_exponent);
  } else {
    ns = static_cast<long double>(ticks) / std::pow(10.0L, std::min<int>(i.resolution_exponent, 28) - 9);
  }
  ns += static_cast<long double>(i.offset_s) * 1e9L;
  constexpr long double kLimit = 4611686018427387904.0L;  // 2^62
  if (!(ns < kLimit)) return static_cast<TimestampNs>(kLimit);
  if (!(ns > -kLimit)) return -static_cast<TimestampNs>(kLimit);
  return static_cast<TimestampNs>(ns);
}

/// One frame found in the file.
struct Frame {
  int link_type = 0;
  TimestampNs stamp_ns = 0;
  const std::uint8_t* data = nullptr;
  std::uint32_t captured = 0;
  std::uint32_t original = 0;
};

}  // namespace

struct PcapReader::Handle {
  std::FILE* file = nullptr;
  std::unique_ptr<FileWindow> window;
  bool pcapng = false;
  bool swap = false;  ///< the file's byte order is not ours
  // classic pcap
  bool nanosecond = false;
  int link_type = 0;
  std::uint32_t snap_limit = kMaxFrameBytes;
  // pcapng
  std::vector<Interface> interfaces;
  // both
  std::optional<TimestampNs> last_stamp_ns;
  log::RateLimitedLogger warn{log::get("capture")};
  ~Handle() {
    if (file != nullptr) std::fclose(file);
  }

  // ---- classic pcap ----
  /// The record header at `p` is well-formed (lengths and fraction in range).
  [[nodiscard]] bool pcap_header_plausible(const std::uint8_t* p) const {
    const std::uint32_t fraction = load32(p + 4, swap);
    const std::uint32_t captured = load32(p + 8, swap);
    const std::uint32_t original = load32(p + 12, swap);
    if (fraction >= (nanosecond ? 1'000'000'000U : 1'000'000U)) return false;
    // A frame has bytes: an all-zero header (zero-filled payload read as a header) is not one.
    if (original == 0 || captured > snap_limit || captured > original || original > kMaxBlockBytes) return false;
    return true;
  }
  [[nodiscard]] TimestampNs pcap_stamp(const std::uint8_t* p) const {
    const TimestampNs fraction = load32(p + 4, swap);
    return static_cast<TimestampNs>(load32(p, swap)) * kNsPerSecond + (nanosecond ? fraction : fraction * 1000);
  }
  [[nodiscard]] bool near_last(TimestampNs stamp) const {
    return !last_stamp_ns || std::llabs(stamp - *last_stamp_ns) <= kMaxStampStepNs;
  }
  /// A record could start at window offset `at`: its header is plausible, near the last stamp, and
  /// the record after it starts with a plausible header or the file ends right after it.
  bool pcap_candidate(std::size_t at) {
    FileWindow& w = *window;
    if (!w.ensure(at + 16)) return false;
    if (!pcap_header_plausible(w.data() + at) || !near_last(pcap_stamp(w.data() + at))) return false;
    const std::size_t next = at + 16 + load32(w.data() + at + 8, swap);
    if (!w.ensure(next + 16)) return w.available() == next;
    return pcap_header_plausible(w.data() + next) && near_last(pcap_stamp(w.data() + next));
  }

  // ---- pcapng ----
  /// A block could start at window offset `at` (known type, sane length, trailing length equal).
  bool block_plausible(std::size_t at, bool* section_header = nullptr) {
    FileWindow& w = *window;
    if (!w.ensure(at + 12)) return false;
    const std::uint8_t* p = w.data() + at;
    std::uint32_t type = load32(p, swap);
    bool block_swap = swap;
    if (load32(p, false) == kBlockSectionHeader) {
      type = kBlockSectionHeader;
      const std::uint32_t magic = load32(p + 8, false);
      if (magic == kByteOrderMagic) {
        block_swap = false;
      } else if (magic == __builtin_bswap32(kByteOrderMagic)) {
        block_swap = true;
      } else {
        return false;
      }
    }
    switch (type) {
      case kBlockSectionHeader:
      case kBlockInterface:
      case kBlockObsoletePacket:
      case kBlockSimplePacket:
      case kBlockNameResolution:
      case kBlockInterfaceStatistics:
      case kBlockEnhancedPacket:
      case kBlockSystemdJournal:
      case kBlockDecryptionSecrets:
      case kBlockCustom:
      case kBlockCustomNoCopy:
        break;
      default:
        return false;
    }
    const std::uint32_t length = load32(p + 4, block_swap);
    if (length < 12 || length % 4 != 0 || length > kMaxBlockBytes) return false;
    if (!w.ensure(at + length)) return false;
    p = w.data() + at;
    if (load32(p + length - 4, block_swap) != length) return false;
    if (type == kBlockEnhancedPacket) {
      if (length < 32) return false;
      if (load32(p + 8, block_swap) >= interfaces.size()) return false;
      const std::uint32_t captured = load32(p + 20, block_swap);
      if (captured > length - 32 || captured > load32(p + 24, block_swap)) return false;
    }
    if (section_header != nullptr) *section_header = type == kBlockSectionHeader;
    return true;
  }
  /// A block could start at window offset `at` and another (or the end of the file) follows it.
  bool block_candidate(std::size_t at) {
    if (!block_plausible(at)) return false;
    const std::uint8_t* p = window->data() + at;
    // A section header carries its own byte order.
    const bool block_swap = load32(p, false) == kBlockSectionHeader ? load32(p + 8, false) != kByteOrderMagic : swap;
    const std::size_t next = at + load32(p + 4, block_swap);
    if (!window->ensure(next + 12)) return window->available() == next;
    return block_plausible(next);
  }
};

PcapReader::PcapReader(const std::filesystem::path& path, CaptureFilter filter)
    : path_(path), filter_(filter), handle_(std::make_unique<Handle>()) {
  Handle& h = *handle_;
  const auto fail = [&](const std::string& why) {
    throw IoError("cannot read capture '" + std::filesystem::absolute(path).string() + "': " + why);
  };
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail("is a directory");
  h.file = std::fopen(path.c_str(), "rb");
  if (h.file == nullptr) fail(std::strerror(errno));
  h.window = std::make_unique<FileWindow>(h.file);
  FileWindow& w = *h.window;
  if (!w.ensure(4)) fail("too short for a pcap or pcapng file header");
  const std::uint32_t magic = load32(w.data(), false);
  if (magic == kBlockSectionHeader) {
    h.pcapng = true;
    if (!w.ensure(12)) fail("pcapng section header cut short");
    const std::uint32_t order = load32(w.data() + 8, false);
    if (order != kByteOrderMagic && order != __builtin_bswap32(kByteOrderMagic)) fail("bad pcapng byte-order magic");
    h.swap = order != kByteOrderMagic;
    if (!h.block_plausible(0)) fail("damaged pcapng section header");
    return;
  }
  if (magic == kPcapMagicMicro || magic == kPcapMagicNano) {
    h.swap = false;
  } else if (magic == __builtin_bswap32(kPcapMagicMicro) || magic == __builtin_bswap32(kPcapMagicNano)) {
    h.swap = true;
  } else {
    fail("not a pcap or pcapng file (unknown magic number)");
  }
  h.nanosecond = load32(w.data(), h.swap) == kPcapMagicNano;
  if (!w.ensure(24)) fail("pcap file header cut short");
  const std::uint16_t major = load16(w.data() + 4, h.swap);
  if (major != 2) fail("unsupported pcap version " + std::to_string(major));
  const std::uint32_t snap = load32(w.data() + 16, h.swap);
  h.snap_limit = snap == 0 || snap > kMaxFrameBytes ? kMaxFrameBytes : snap;
  h.link_type = static_cast<int>(load32(w.data() + 20, h.swap) & 0x0FFFFFFFU);
  w.consume(24);
}

PcapReader::~PcapReader() = default;

bool PcapReader::resync(bool cut_if_none) {
  Handle& h = *handle_;
  FileWindow& w = *h.window;
  const std::uint64_t from = w.offset();
  const std::size_t step = h.pcapng ? 4 : 1;
  const std::size_t header = h.pcapng ? 12 : 16;
  std::size_t at = step;
  for (;;) {
    if (!w.ensure(at + header)) {
      // Nothing plausible before the end. A record that runs past the end is a cut file (the caller
      // says so); anything else is damage, and the rest of the file is passed over.
      if (cut_if_none) return false;
      ++stats_.resyncs;
      ++stats_.damaged_records;
      stats_.skipped_bytes += w.available();
      h.warn.warn("{}: damaged {} at byte {}, no valid record after it; {} bytes to the end skipped",
                  path_.string(), h.pcapng ? "block" : "record header", from, w.available());
      w.consume(w.available());
      return false;
    }
    if (h.pcapng ? h.block_candidate(at) : h.pcap_candidate(at)) break;
    at += step;
    // Keep the window from growing without bound while scanning a long damaged stretch.
    if (at > (4U << 20)) {
      stats_.skipped_bytes += at;
      w.consume(at);
      at = 0;
    }
  }
  ++stats_.resyncs;
  ++stats_.damaged_records;
  stats_.skipped_bytes += at;
  w.consume(at);
  h.warn.warn("{}: damaged {} at byte {}; {} bytes skipped, reading on at byte {}", path_.string(),
              h.pcapng ? "block" : "record header", from, w.offset() - from, w.offset());
  return true;
}

std::optional<CapturedPacket> PcapReader::next() {
  if (!status_.is_ok() || finished_) return std::nullopt;
  Handle& h = *handle_;
  FileWindow& w = *h.window;
  for (;;) {
    Frame frame;
    if (!h.pcapng) {
      if (!w.ensure(16)) {
        if (w.read_error()) {
          status_ = Status(StatusCode::kIoError, path_.string() + ": read error at byte " + std::to_string(w.offset()));
        } else if (w.available() != 0) {
          status_ = Status(StatusCode::kTruncated, path_.string() + ": the file ends inside a record header at byte " +
                                                       std::to_string(w.offset()));
        }
        finished_ = true;
        return std::nullopt;
      }
      if (!h.pcap_header_plausible(w.data())) {
        resync();
        continue;
      }
      const std::uint32_t captured = load32(w.data() + 8, h.swap);
      const TimestampNs stamp = h.pcap_stamp(w.data());
      if (!h.near_last(stamp)) {
        // Far from the last good stamp: a damaged header, unless the next record agrees with it.
        const std::size_t next = 16 + static_cast<std::size_t>(captured);
        const bool next_ok = w.ensure(next + 16) && h.pcap_header_plausible(w.data() + next);
        if (!next_ok || std::llabs(h.pcap_stamp(w.data() + next) - stamp) > kMaxStampStepNs) {
          resync();
          continue;
        }
      }
      if (!w.ensure(16 + static_cast<std::size_t>(captured))) {
        // Past the end of the file: a cut file, or a damaged length with records after it.
        const std::uint64_t at = w.offset();
        const std::size_t have = w.available() - 16;
        if (w.read_error()) {
          status_ = Status(StatusCode::kIoError, path_.string() + ": read error at byte " + std::to_string(at));
        } else if (resync(/*cut_if_none=*/true)) {
          continue;
        } else {
          status_ = Status(StatusCode::kTruncated, path_.string() + ": the file ends inside the record at byte " +
                                                       std::to_string(at) + " (" + std::to_string(have) + " of " +
                                                       std::to_string(captured) + " bytes)");
        }
        finished_ = true;
        return std::nullopt;
      }
      frame.link_type = h.link_type;
      frame.stamp_ns = stamp;
      frame.data = w.data() + 16;
      frame.captured = captured;
      frame.original = load32(w.data() + 12, h.swap);
      w.consume(16 + static_cast<std::size_t>(captured));
    } else {
      if (!w.ensure(12)) {
        if (w.read_error()) {
          status_ = Status(StatusCode::kIoError, path_.string() + ": read error at byte " + std::to_string(w.offset()));
        } else if (w.available() != 0) {
          status_ = Status(StatusCode::kTruncated,
                           path_.string() + ": the file ends inside a block at byte " + std::to_string(w.offset()));
        }
        finished_ = true;
        return std::nullopt;
      }
      bool section = false;
      if (!h.block_plausible(0, &section)) {
        // A block cut short by the end of the file (and nothing valid after it) is a truncation.
        const std::uint32_t length = load32(w.data() + 4, h.swap);
        const std::uint64_t at = w.offset();
        const std::size_t have = w.available();
        const bool past_end = length >= 12 && length % 4 == 0 && length <= kMaxBlockBytes && !w.ensure(length);
        if (w.read_error()) {
          status_ = Status(StatusCode::kIoError, path_.string() + ": read error at byte " + std::to_string(at));
        } else if (resync(past_end)) {
          continue;
        } else if (past_end) {
          status_ = Status(StatusCode::kTruncated, path_.string() + ": the file ends inside the block at byte " +
                                                       std::to_string(at) + " (" + std::to_string(have) + " of " +
                                                       std::to_string(length) + " bytes)");
        }
        finished_ = true;
        return std::nullopt;
      }
      const std::uint8_t* p = w.data();
      if (section) {
        h.swap = load32(p + 8, false) != kByteOrderMagic;
        h.interfaces.clear();
      }
      const std::uint32_t type = section ? kBlockSectionHeader : load32(p, h.swap);
      const std::uint32_t length = load32(p + 4, h.swap);
      bool have_frame = false;
      if (type == kBlockInterface && length >= 20) {
        Interface i;
        i.link_type = load16(p + 8, h.swap);
        i.snap_length = load32(p + 12, h.swap);
        // Options: code, length, value padded to 4; if_tsresol (9) and if_tsoffset (14) matter here.
        std::size_t o = 16;
        while (o + 4 <= length - 4) {
          const std::uint16_t code = load16(p + o, h.swap);
          const std::uint16_t size = load16(p + o + 2, h.swap);
          if (code == 0 || o + 4 + size > length - 4) break;
          if (code == 9 && size >= 1) {
            i.resolution_power_of_two = (p[o + 4] & 0x80) != 0;
            i.resolution_exponent = p[o + 4] & 0x7F;
          } else if (code == 14 && size >= 8) {
            std::uint64_t v = 0;
            std::memcpy(&v, p + o + 4, 8);
            if (h.swap) v = __builtin_bswap64(v);
            i.offset_s = static_cast<std::int64_t>(v);
          }
          o += 4 + ((size + 3U) & ~3U);
        }
        h.interfaces.push_back(i);
      } else if (type == kBlockEnhancedPacket) {
        const Interface& i = h.interfaces[load32(p + 8, h.swap)];
        const std::uint64_t ticks = (static_cast<std::uint64_t>(load32(p + 12, h.swap)) << 32) | load32(p + 16, h.swap);
        frame = {i.link_type, ticks_to_ns(ticks, i), p + 28, load32(p + 20, h.swap), load32(p + 24, h.swap)};
        have_frame = true;
      } else if (type == kBlockObsoletePacket && length >= 32) {
        const std::uint16_t id = load16(p + 8, h.swap);
        const std::uint32_t captured = load32(p + 20, h.swap);
        if (id < h.interfaces.size() && captured <= length - 32) {
          const Interface& i = h.interfaces[id];
          const std::uint64_t ticks = (static_cast<std::uint64_t>(load32(p + 12, h.swap)) << 32) | load32(p + 16, h.swap);
          frame = {i.link_type, ticks_to_ns(ticks, i), p + 28, captured, load32(p + 24, h.swap)};
          have_frame = true;
        }
      } else if (type == kBlockSimplePacket && length >= 16 && !h.interfaces.empty()) {
        const Interface& i = h.interfaces.front();
        const std::uint32_t original = load32(p + 8, h.swap);
        std::uint32_t captured = std::min(original, length - 16);
        if (i.snap_length != 0) captured = std::min(captured, i.snap_length);
        // No time stamp in the block: the last one seen stands in.
        frame = {i.link_type, h.last_stamp_ns.value_or(0), p + 12, captured, original};
        have_frame = true;
      }
      // consume() only moves the read position: frame.data stays valid until the next ensure().
      w.consume(length);
      if (!have_frame) continue;
    }
    h.last_stamp_ns = frame.stamp_ns;
    ++stats_.frames;
    if (frame.captured < frame.original) ++stats_.truncated;  // snap length cut it; parse what is there
    auto packet = parse_frame(frame.link_type, frame.data, frame.captured, frame.stamp_ns, stats_);
    if (!packet) continue;
    if (!filter_.any_transport && packet->transport != filter_.transport) continue;
    if (filter_.port != 0 && packet->source_port != filter_.port && packet->destination_port != filter_.port) {
      continue;
    }
    return packet;
  }
}

}  // namespace cooptraj::capture
