// In-memory packet source and the clock jump detector.

#include "cooptraj/lidar_io/packet_source.hpp"

namespace cooptraj::lidar_io {

std::optional<RawPacket> MemoryPacketSource::next() {
  if (index_ >= packets_.size()) return std::nullopt;
  RawPacket p = std::move(packets_[index_++]);
  ++stats_.packets;
  stats_.bytes += p.bytes.size();
  return p;
}

bool ClockJumpDetector::check(TimestampNs stamp_ns) {
  const bool jump = have_ && (stamp_ns < previous_ || stamp_ns - previous_ > max_forward_ns_);
  have_ = true;
  previous_ = stamp_ns;
  return jump;
}

}  // namespace cooptraj::lidar_io
