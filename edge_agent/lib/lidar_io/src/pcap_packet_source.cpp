// pcap / pcapng replay through cooptraj::capture.

#include "cooptraj/lidar_io/pcap_packet_source.hpp"

#include <chrono>
#include <thread>

#include "cooptraj/capture/pcap_reader.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::lidar_io {
namespace {
std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

PcapPacketSource::PcapPacketSource(const std::filesystem::path& path, const PcapSourceConfig& config)
    : path_(path), config_(config) {
  if (config_.real_time && !(config_.speed > 0.0)) throw ConfigError("pcap replay speed must be positive");
  capture::CaptureFilter filter;
  filter.any_transport = false;
  filter.transport = capture::Transport::kUdp;
  filter.port = config_.port;
  reader_ = std::make_unique<capture::PcapReader>(path, filter);
}

PcapPacketSource::~PcapPacketSource() = default;

std::optional<RawPacket> PcapPacketSource::next() {
  if (finished_) return std::nullopt;
  auto captured = reader_->next();
  if (!captured) {
    finished_ = true;
    return std::nullopt;
  }
  if (clock_.check(captured->stamp_ns)) {
    ++stats_.clock_jumps;
    paced_ = false;  // re-anchor the pacing after a jump
  }
  if (config_.real_time) {
    const std::int64_t now = steady_ns();
    if (!paced_) {
      paced_ = true;
      first_capture_ns_ = captured->stamp_ns;
      first_wall_ns_ = now;
    } else {
      const double offset = static_cast<double>(captured->stamp_ns - first_capture_ns_) / config_.speed;
      const std::int64_t due = first_wall_ns_ + static_cast<std::int64_t>(offset);
      if (due > now) std::this_thread::sleep_for(std::chrono::nanoseconds(due - now));
    }
  }
  RawPacket p;
  p.stamp_ns = captured->stamp_ns;
  p.bytes = std::move(captured->payload);
  ++stats_.packets;
  stats_.bytes += p.bytes.size();
  return p;
}

PacketSourceStats PcapPacketSource::stats() const {
  PacketSourceStats s = stats_;
  const auto& c = reader_->stats();
  s.truncated = c.truncated;
  const std::uint64_t seen = c.udp + c.tcp;
  s.skipped = c.skipped_non_ip + c.skipped_other_protocol + c.skipped_fragment + (seen > stats_.packets ? seen - stats_.packets : 0);
  s.errors = reader_->status().is_ok() ? 0 : 1;
  s.damaged_records = c.damaged_records;
  s.skipped_bytes = c.skipped_bytes;
  return s;
}

std::string PcapPacketSource::describe() const { return "pcap " + path_.string(); }

std::string PcapPacketSource::end_reason() const {
  return reader_->status().is_ok() ? std::string() : reader_->status().to_string();
}

}  // namespace cooptraj::lidar_io
