#include "cooptraj/gnss_io/tcp_reassembler.hpp"

namespace cooptraj::gnss_io {
namespace {
// Signed distance of `seq` from `ref` in 32-bit sequence space.
std::int32_t distance(std::uint32_t seq, std::uint32_t ref) noexcept { return static_cast<std::int32_t>(seq - ref); }
}  // namespace

void TcpReassembler::add(std::uint32_t sequence, const std::vector<std::uint8_t>& payload, std::vector<std::uint8_t>& out) {
  if (payload.empty()) return;
  ++stats_.segments;
  if (!started_) {
    started_ = true;
    next_ = sequence;
  }
  const std::int32_t d = distance(sequence, next_);
  if (d > 0) {
    ++stats_.out_of_order;
    auto& held = pending_[sequence];
    if (payload.size() > held.size()) held = payload;
    if (pending_.size() > max_pending_) {
      // Give up on the gap: continue at the nearest held segment.
      auto nearest = pending_.begin();
      for (auto it = pending_.begin(); it != pending_.end(); ++it) {
        if (distance(it->first, next_) < distance(nearest->first, next_)) nearest = it;
      }
      ++stats_.gaps;
      stats_.gap_bytes += static_cast<std::uint64_t>(distance(nearest->first, next_));
      next_ = nearest->first;
      drain(out);
    }
    return;
  }
  const auto overlap = static_cast<std::size_t>(-static_cast<std::int64_t>(d));
  if (overlap >= payload.size()) {
    stats_.duplicate_bytes += payload.size();
    return;
  }
  stats_.duplicate_bytes += overlap;
  out.insert(out.end(), payload.begin() + static_cast<std::ptrdiff_t>(overlap), payload.end());
  next_ += static_cast<std::uint32_t>(payload.size() - overlap);
  drain(out);
}

void TcpReassembler::drain(std::vector<std::uint8_t>& out) {
  bool progressed = true;
  while (progressed && !pending_.empty()) {
    progressed = false;
    for (auto it = pending_.begin(); it != pending_.end(); ++it) {
      const std::int32_t d = distance(it->first, next_);
      if (d > 0) continue;
      const auto overlap = static_cast<std::size_t>(-static_cast<std::int64_t>(d));
      const std::vector<std::uint8_t>& p = it->second;
      if (overlap < p.size()) {
        stats_.duplicate_bytes += overlap;
        out.insert(out.end(), p.begin() + static_cast<std::ptrdiff_t>(overlap), p.end());
        next_ += static_cast<std::uint32_t>(p.size() - overlap);
      } else {
        stats_.duplicate_bytes += p.size();
      }
      pending_.erase(it);
      progressed = true;
      break;
    }
  }
}

void TcpReassembler::flush(std::vector<std::uint8_t>& out) {
  while (!pending_.empty()) {
    auto nearest = pending_.begin();
    for (auto it = pending_.begin(); it != pending_.end(); ++it) {
      if (distance(it->first, next_) < distance(nearest->first, next_)) nearest = it;
    }
    const std::int32_t d = distance(nearest->first, next_);
    if (d > 0) {
      ++stats_.gaps;
      stats_.gap_bytes += static_cast<std::uint64_t>(d);
      next_ = nearest->first;
    }
    drain(out);
  }
}

}  // namespace cooptraj::gnss_io
