#pragma once
/// @file byte_source.hpp
/// `ByteSource`: where the bytes of a GNSS receiver come from. Live (serial
/// port, UDP, TCP client), replay (pcap / pcapng, log file) and in-memory
/// implementations share this interface, so every decoder test runs in memory.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::gnss_io {

/// A run of bytes and when they arrived.
struct ByteChunk {
  std::vector<std::uint8_t> bytes;
  bool has_receive_time = false;    ///< false for plain files (no arrival time recorded)
  TimestampNs receive_stamp_ns = 0; ///< arrival (live) or capture (pcap) time [ns since epoch]
  std::uint32_t stream_id = 0;      ///< sub-stream (one per TCP connection / UDP peer in a pcap); 0 otherwise
};

/// Wall-clock source of live adapters (defaults to the system real-time clock).
using ClockFn = std::function<TimestampNs()>;
/// CLOCK_REALTIME [ns since the Unix epoch].
[[nodiscard]] TimestampNs system_clock_ns() noexcept;

/// Byte stream interface.
/// What a recorded source (a capture) passed over at damaged records.
struct SourceDamage {
  std::uint64_t damaged_records = 0;  ///< records / blocks with a damaged header, not read
  std::uint64_t skipped_bytes = 0;    ///< bytes passed over to the next valid record
};

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Waits up to `timeout_ns` for bytes. ok: `out` holds >= 1 byte;
  /// kUnavailable: nothing arrived in time, or the stream ended (`at_end()`);
  /// kIoError: the OS refused the read (the source stays usable or ends).
  [[nodiscard]] virtual Status read(ByteChunk& out, DurationNs timeout_ns) = 0;
  /// True once no more bytes will come (file end, peer closed, capture end).
  [[nodiscard]] virtual bool at_end() const noexcept = 0;
  /// e.g. "serial /dev/ttyUSB0 @ 115200", "udp 0.0.0.0:3001", "pcap corrimudata.pcap".
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Damaged records passed over so far (captures; none for the others).
  [[nodiscard]] virtual SourceDamage damage() const { return {}; }
};

/// Chunks given up front (tests, fuzzing, replays built in memory).
class MemoryByteSource final : public ByteSource {
 public:
  explicit MemoryByteSource(std::vector<ByteChunk> chunks);
  [[nodiscard]] Status read(ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return chunks_.empty(); }
  [[nodiscard]] std::string describe() const override { return "memory"; }

 private:
  std::deque<ByteChunk> chunks_;
};

/// A raw log file (receiver output saved with cat / minicom / NovAtel Connect).
/// Chunks have no receive time.
class FileByteSource final : public ByteSource {
 public:
  /// @throws cooptraj::IoError naming the file when it cannot be opened.
  explicit FileByteSource(const std::filesystem::path& path, std::size_t chunk_bytes = 4096);
  [[nodiscard]] Status read(ByteChunk& out, DurationNs timeout_ns) override;
  [[nodiscard]] bool at_end() const noexcept override { return at_end_; }
  [[nodiscard]] std::string describe() const override { return "file " + path_.string(); }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::size_t chunk_bytes_;
  bool at_end_ = false;
};

}  // namespace cooptraj::gnss_io
