#pragma once
/// @file pcap_reader.hpp
/// Reads captured network traffic (classic pcap and pcapng, own record reader)
/// and hands out the UDP datagrams and TCP segment payloads it carries, with
/// their capture time: the replay side of every network sensor (Velodyne
/// UDP, NovAtel / NMEA over UDP or TCP).
///
/// Link types: Ethernet (with 802.1Q VLAN tags), Linux cooked (SLL, SLL2) and
/// raw IPv4. IPv4 only; fragmented datagrams, non-UDP/TCP protocols and
/// truncated frames are skipped and counted, never a crash. A damaged record
/// header (pcap: captured length above the snap length or the original length,
/// a fraction out of range, a stamp a day from its neighbours; pcapng: unknown
/// block type, bad or unequal block lengths) does not end reading: the reader
/// scans forward for the next header that is plausible and followed by another
/// plausible one, counts the damaged record and the bytes it passed over, logs
/// (rate-limited, logger "capture") and goes on.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::capture {

enum class Transport : std::uint8_t { kUdp, kTcp };

/// One UDP datagram or TCP segment payload.
struct CapturedPacket {
  TimestampNs stamp_ns = 0;          ///< capture time (ns since the Unix epoch)
  Transport transport = Transport::kUdp;
  std::array<std::uint8_t, 4> source_ip{};
  std::array<std::uint8_t, 4> destination_ip{};
  std::uint16_t source_port = 0;
  std::uint16_t destination_port = 0;
  std::uint32_t tcp_sequence = 0;    ///< TCP only
  std::vector<std::uint8_t> payload; ///< may be empty for TCP (pure ACK)
};

/// Counters of what was read and skipped.
struct CaptureStats {
  std::uint64_t frames = 0;          ///< link-layer frames read
  std::uint64_t udp = 0;
  std::uint64_t tcp = 0;
  std::uint64_t skipped_non_ip = 0;   ///< ARP, IPv6, unknown link types
  std::uint64_t skipped_other_protocol = 0;
  std::uint64_t skipped_fragment = 0;
  std::uint64_t truncated = 0;        ///< frame shorter than its headers say
  std::uint64_t ip_length_mismatch = 0;  ///< IPv4 total length disagrees with the frame (used what was captured)
  std::uint64_t resyncs = 0;          ///< damaged headers after which the reader scanned for the next record
  std::uint64_t damaged_records = 0;  ///< records (pcapng: blocks) lost to damaged headers
  std::uint64_t skipped_bytes = 0;    ///< bytes passed over while scanning for the next record
};

/// Which packets to keep (0 = any).
struct CaptureFilter {
  Transport transport = Transport::kUdp;
  bool any_transport = true;
  std::uint16_t port = 0;  ///< source or destination port
};

class PcapReader {
 public:
  /// Opens a pcap or pcapng file; throws cooptraj::IoError naming it when it
  /// does not exist or is not a capture.
  explicit PcapReader(const std::filesystem::path& path, CaptureFilter filter = {});
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  /// The next packet passing the filter; nullopt at the end of the file.
  /// A damaged record header is passed over (see the file comment); a file
  /// that ends inside a record or a read error ends reading with `status()`
  /// telling why.
  std::optional<CapturedPacket> next();

  [[nodiscard]] const CaptureStats& stats() const noexcept { return stats_; }
  /// ok, or why reading stopped early (a file cut inside a record, a read error).
  [[nodiscard]] const Status& status() const noexcept { return status_; }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 private:
  struct Handle;
  /// Scans from the damaged header at the read position to the next plausible one, counting the
  /// damage; false when none is left before the end. With `cut_if_none` (the record runs past the
  /// end of the file) finding none is a cut file: nothing counted, the caller reports it.
  bool resync(bool cut_if_none = false);
  std::filesystem::path path_;
  CaptureFilter filter_;
  std::unique_ptr<Handle> handle_;
  CaptureStats stats_;
  Status status_;
  bool finished_ = false;
};

/// Parses one link-layer frame (exposed for tests and fuzzing). `link_type` is
/// the pcap DLT (1 = Ethernet, 113 = Linux SLL, 276 = SLL2, 101/12/228 = raw IP).
/// Returns nullopt (and counts why in `stats`) when the frame carries no
/// IPv4 UDP/TCP payload.
std::optional<CapturedPacket> parse_frame(int link_type, const std::uint8_t* data, std::size_t size,
                                          TimestampNs stamp_ns, CaptureStats& stats);

}  // namespace cooptraj::capture
