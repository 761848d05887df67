#pragma once
/// @file pcap_writer.hpp
/// Writes UDP datagrams as a classic pcap capture (LINKTYPE_ETHERNET), each
/// wrapped in real Ethernet II / IPv4 / UDP headers (IPv4 header checksum and
/// UDP checksum filled in), so Wireshark, tcpdump, libpcap and this project's
/// PcapReader read it like a capture of the real sensor. The default flow is
/// a Velodyne's: 192.168.1.201:2368 -> 255.255.255.255:2368.
///
/// Writes over a std::ostream (tests write into a std::stringstream) or a
/// file it opens. Every record is flushed by default, so a crash leaves all
/// finished records readable.

#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <ostream>
#include <span>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::capture {

/// Resolution of the record time stamps (chooses the file's magic number).
enum class PcapTimeResolution : std::uint8_t {
  kMicrosecond,  ///< magic 0xA1B2C3D4 (readable by every tool)
  kNanosecond,   ///< magic 0xA1B23C4D
};

/// One end of a UDP flow.
struct UdpEndpoint {
  std::array<std::uint8_t, 6> mac{};  ///< Ethernet address
  std::array<std::uint8_t, 4> ip{};   ///< IPv4 address
  std::uint16_t port = 0;             ///< UDP port
};

/// Addresses of the datagrams written.
struct UdpFlow {
  /// A Velodyne's factory address (MAC in Velodyne's OUI 60:76:88).
  UdpEndpoint source{{0x60, 0x76, 0x88, 0x00, 0x00, 0x01}, {192, 168, 1, 201}, 2368};
  /// Broadcast, as a Velodyne sends by default.
  UdpEndpoint destination{{0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}, {255, 255, 255, 255}, 2368};
  std::uint8_t ttl = 64;  ///< IPv4 time to live
};

/// Writer settings.
struct PcapWriterConfig {
  PcapTimeResolution resolution = PcapTimeResolution::kNanosecond;
  std::uint32_t snap_length = 65535;  ///< the header's snaplen [bytes]; longer frames are refused
  UdpFlow flow;                       ///< used by write_udp without a flow
  bool udp_checksum = true;           ///< fill the UDP checksum (false: 0 = none, as Velodyne firmware sends)
  bool flush_every_record = true;     ///< flush after each record (crash-safe)
};

/// Counters of the writer.
struct PcapWriterStats {
  std::uint64_t records = 0;  ///< records written
  std::uint64_t bytes = 0;    ///< bytes written, headers included
  std::uint64_t refused = 0;  ///< datagrams refused (too large, negative time)
  std::uint64_t errors = 0;   ///< stream failures
};

/// Maximum UDP payload in one unfragmented IPv4 datagram [bytes].
inline constexpr std::size_t kMaxUdpPayloadBytes = 65'507;

/// Classic pcap writer.
class PcapWriter {
 public:
  /// Writes the global header to `out` (not owned; must outlive the writer).
  /// Throws cooptraj::IoError when the stream refuses the header.
  explicit PcapWriter(std::ostream& out, const PcapWriterConfig& config = {});
  /// Creates (truncates) `path` and writes the global header; throws
  /// cooptraj::IoError naming the file when that fails.
  explicit PcapWriter(const std::filesystem::path& path, const PcapWriterConfig& config = {});
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  /// Writes one datagram of the configured flow captured at `stamp_ns`
  /// (ns since the Unix epoch). kInvalidArgument for a payload over
  /// kMaxUdpPayloadBytes or the snap length, kOutOfRange for a negative time,
  /// kIoError when the stream fails; nothing is written then.
  Status write_udp(TimestampNs stamp_ns, std::span<const std::uint8_t> payload);
  /// Same with explicit addresses (e.g. several sensors in one capture).
  Status write_udp(TimestampNs stamp_ns, std::span<const std::uint8_t> payload, const UdpFlow& flow);
  /// Writes one ready-made Ethernet frame.
  Status write_frame(TimestampNs stamp_ns, std::span<const std::uint8_t> frame);
  /// Flushes the stream; kIoError when it fails.
  Status flush();

  [[nodiscard]] const PcapWriterStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const PcapWriterConfig& config() const noexcept { return config_; }

 private:
  void write_header();

  PcapWriterConfig config_;
  std::unique_ptr<std::ofstream> file_;
  std::ostream* out_ = nullptr;
  std::uint16_t ip_identification_ = 0;
  std::vector<std::uint8_t> scratch_;
  PcapWriterStats stats_;
};

/// Builds the Ethernet II / IPv4 / UDP frame carrying `payload` (exposed for
/// tests). `ip_identification` is the IPv4 id field. The caller keeps the
/// payload within kMaxUdpPayloadBytes.
void build_udp_frame(const UdpFlow& flow, std::span<const std::uint8_t> payload, std::uint16_t ip_identification,
                     bool udp_checksum, std::vector<std::uint8_t>& frame);

/// The Internet checksum (RFC 1071) of `bytes`: ones' complement of the ones'
/// complement sum of 16-bit big-endian words. 0 when summed over a header
/// whose checksum field is filled in correctly.
std::uint16_t internet_checksum(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace cooptraj::capture
