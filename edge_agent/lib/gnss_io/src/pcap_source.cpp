#include "cooptraj/gnss_io/pcap_source.hpp"

#include "cooptraj/capture/pcap_reader.hpp"

namespace cooptraj::gnss_io {
namespace {
std::uint32_t ip_u32(const std::array<std::uint8_t, 4>& a) {
  return (static_cast<std::uint32_t>(a[0]) << 24) | (static_cast<std::uint32_t>(a[1]) << 16) |
         (static_cast<std::uint32_t>(a[2]) << 8) | a[3];
}
}  // namespace

PcapByteSource::PcapByteSource(const std::filesystem::path& path, PcapSourceConfig config) : path_(path) {
  capture::CaptureFilter filter;
  filter.any_transport = true;
  filter.port = config.port;
  reader_ = std::make_unique<capture::PcapReader>(path, filter);
}

PcapByteSource::~PcapByteSource() = default;

std::uint32_t PcapByteSource::stream_id(const Key& key) {
  const auto [it, inserted] = ids_.try_emplace(key, static_cast<std::uint32_t>(ids_.size() + 1));
  return it->second;
}

Status PcapByteSource::read(ByteChunk& out, DurationNs /*timeout_ns*/) {
  while (ready_.empty() && !at_end_) {
    auto packet = reader_->next();
    if (!packet) {
      // End of capture: hand out what the reassemblers still hold behind gaps.
      at_end_ = true;
      for (auto& [id, r] : tcp_) {
        ByteChunk c;
        r.flush(c.bytes);
        if (c.bytes.empty()) continue;
        c.has_receive_time = true;
        c.receive_stamp_ns = last_stamp_ns_;
        c.stream_id = id;
        ready_.push_back(std::move(c));
      }
      break;
    }
    if (packet->payload.empty()) continue;
    ++packets_;
    last_stamp_ns_ = packet->stamp_ns;
    const bool tcp = packet->transport == capture::Transport::kTcp;
    const std::uint32_t id = stream_id(Key{ip_u32(packet->source_ip), packet->source_port,
                                           ip_u32(packet->destination_ip), packet->destination_port, tcp});
    ByteChunk c;
    c.has_receive_time = true;
    c.receive_stamp_ns = packet->stamp_ns;
    c.stream_id = id;
    if (tcp) {
      tcp_[id].add(packet->tcp_sequence, packet->payload, c.bytes);
      if (c.bytes.empty()) continue;
    } else {
      c.bytes = std::move(packet->payload);
    }
    ready_.push_back(std::move(c));
  }
  if (ready_.empty()) return {StatusCode::kUnavailable, "end of capture"};
  out = std::move(ready_.front());
  ready_.pop_front();
  return Status::ok();
}

TcpReassemblyStats PcapByteSource::tcp_stats() const {
  TcpReassemblyStats sum;
  for (const auto& [id, r] : tcp_) {
    const auto& s = r.stats();
    sum.segments += s.segments;
    sum.duplicate_bytes += s.duplicate_bytes;
    sum.out_of_order += s.out_of_order;
    sum.gaps += s.gaps;
    sum.gap_bytes += s.gap_bytes;
  }
  return sum;
}

Status PcapByteSource::capture_status() const { return reader_->status(); }

SourceDamage PcapByteSource::damage() const {
  return {reader_->stats().damaged_records, reader_->stats().skipped_bytes};
}

}  // namespace cooptraj::gnss_io
