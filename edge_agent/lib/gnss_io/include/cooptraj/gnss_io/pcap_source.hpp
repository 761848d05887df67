#pragma once
/// @file pcap_source.hpp
/// Replays GNSS traffic from a pcap / pcapng capture (via cooptraj::capture):
/// UDP datagrams as they are, TCP connections reassembled per direction. Each
/// chunk carries the capture time and a `stream_id` per (address, port) pair
/// and direction, so callers keep one decoder per stream.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <tuple>

#include "cooptraj/gnss_io/byte_source.hpp"
#include "cooptraj/gnss_io/tcp_reassembler.hpp"

namespace cooptraj::capture {
class PcapReader;
}

namespace cooptraj::gnss_io {

/// Which packets of the capture to use.
struct PcapSourceConfig {
  std::uint16_t port = 0;  ///< source or destination port; 0 = all UDP and TCP
};

/// Replay of a capture. Not thread-safe.
class PcapByteSource final : public ByteSource {
 public:
  /// @throws cooptraj::IoError naming the file when it is not a readable capture.
  explicit PcapByteSource(const std::filesystem::path& path, PcapSourceConfig config = {});
  ~PcapByteSource() override;
  PcapByteSource(const PcapByteSource&) = delete;
  PcapByteSource& operator=(const PcapByteSource&) = delete;

  /// Never waits (`timeout_ns` ignored).
  [[nodiscard]] Status read(ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return at_end_; }
  [[nodiscard]] std::string describe() const override { return "pcap " + path_.string(); }

  /// Packets read from the capture (UDP + TCP with payload).
  [[nodiscard]] std::uint64_t packets() const noexcept { return packets_; }
  /// Summed TCP reassembly counters of every connection.
  [[nodiscard]] TcpReassemblyStats tcp_stats() const;
  /// ok, or why the capture ended early (cut inside a record, read error).
  [[nodiscard]] Status capture_status() const;
  /// Records with a damaged header the reader passed over, and the bytes it skipped.
  [[nodiscard]] SourceDamage damage() const override;

 private:
  using Key = std::tuple<std::uint32_t, std::uint16_t, std::uint32_t, std::uint16_t, bool>;
  std::uint32_t stream_id(const Key& key);

  std::filesystem::path path_;
  std::unique_ptr<capture::PcapReader> reader_;
  std::map<Key, std::uint32_t> ids_;
  std::map<std::uint32_t, TcpReassembler> tcp_;
  std::deque<ByteChunk> ready_;
  std::uint64_t packets_ = 0;
  bool at_end_ = false;
  TimestampNs last_stamp_ns_ = 0;
};

}  // namespace cooptraj::gnss_io
