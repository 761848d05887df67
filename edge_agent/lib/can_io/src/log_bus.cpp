#include <algorithm>
#include <thread>

#include "cooptraj/can_io/can_bus.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::can_io {
namespace {

std::unique_ptr<std::ifstream> open_log(const std::filesystem::path& path) {
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*file) throw IoError(path.string() + ": cannot open CAN log");
  return file;
}

}  // namespace

LogBus::LogBus(const std::filesystem::path& path, LogBusConfig config, const Clock& clock)
    : file_(open_log(path)),
      source_name_(path.string()),
      config_(std::move(config)),
      clock_(clock),
      reader_(*file_, config_.reader),
      warn_(log::get("can"), config_.warn_limit) {
  if (config_.speed < 0.0) throw ConfigError("can log replay speed must be >= 0");
}

LogBus::LogBus(std::istream& input, std::string source_name, LogBusConfig config, const Clock& clock)
    : source_name_(std::move(source_name)),
      config_(std::move(config)),
      clock_(clock),
      reader_(input, config_.reader),
      warn_(log::get("can"), config_.warn_limit) {
  if (config_.speed < 0.0) throw ConfigError("can log replay speed must be >= 0");
}

bool LogBus::fetch() {
  while (!ended_) {
    can::CandumpReader::Item item = reader_.next();
    switch (item.kind) {
      case can::CandumpReader::Item::Kind::kEnd: ended_ = true; return false;
      case can::CandumpReader::Item::Kind::kRejected:
        ++counters_.rejected;
        ++counters_.rejected_by_reason[item.rejection.status.code()];
        warn_.warn("{}:{}: skipped line: {}", source_name_, item.rejection.line_number,
                   item.rejection.status.to_string());
        continue;
      case can::CandumpReader::Item::Kind::kFrame: break;
    }
    if (!config_.interfaces.empty() && std::find(config_.interfaces.begin(), config_.interfaces.end(),
                                                 item.frame.interface) == config_.interfaces.end()) {
      continue;
    }
    pending_ = std::move(item.frame);
    return true;
  }
  return false;
}

Result<can::CanFrame> LogBus::receive(DurationNs timeout_ns) {
  if (!pending_ && !fetch()) return Status{StatusCode::kUnavailable, "end of log"};
  const TimestampNs log_ns = pending_->receive_stamp_ns;
  if (config_.speed > 0.0) {
    if (!started_) {
      started_ = true;
      first_log_ns_ = log_ns;
      first_wall_ns_ = clock_.now_ns();
    }
    // Due time on the clock; a backward log step is due at once.
    const double offset_ns = static_cast<double>(std::max<DurationNs>(0, log_ns - first_log_ns_)) / config_.speed;
    const TimestampNs due_ns = first_wall_ns_ + static_cast<DurationNs>(offset_ns);
    DurationNs wait_ns = due_ns - clock_.now_ns();
    if (wait_ns > 0) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(std::min(wait_ns, std::max<DurationNs>(timeout_ns, 0))));
      wait_ns = due_ns - clock_.now_ns();
      if (wait_ns > 0) return Status{StatusCode::kUnavailable, "timeout"};
    }
  }
  can::CanFrame frame = std::move(*pending_);
  pending_.reset();
  if (config_.restamp_receive) frame.receive_stamp_ns = clock_.now_ns();
  ++counters_.frames;
  if (frame.error) ++counters_.error_frames;
  return frame;
}

Status LogBus::send(const can::CanFrame& /*frame*/) { return {StatusCode::kUnavailable, "a log replay cannot send"}; }

CanBusCounters LogBus::counters() const {
  CanBusCounters c = counters_;
  c.clock_jumps = reader_.counters().clock_jumps_forward + reader_.counters().clock_jumps_backward;
  return c;
}

void MemoryBus::push(can::CanFrame frame) {
  {
    const std::lock_guard lock(mutex_);
    queue_.push_back(std::move(frame));
  }
  ready_.notify_one();
}

void MemoryBus::close() {
  {
    const std::lock_guard lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

std::vector<can::CanFrame> MemoryBus::sent() const {
  const std::lock_guard lock(mutex_);
  return sent_;
}

Result<can::CanFrame> MemoryBus::receive(DurationNs timeout_ns) {
  std::unique_lock lock(mutex_);
  ready_.wait_for(lock, std::chrono::nanoseconds(std::max<DurationNs>(timeout_ns, 0)),
                  [&] { return !queue_.empty() || closed_; });
  if (queue_.empty()) return Status{StatusCode::kUnavailable, closed_ ? "bus closed" : "timeout"};
  can::CanFrame frame = std::move(queue_.front());
  queue_.pop_front();
  ++counters_.frames;
  if (frame.error) ++counters_.error_frames;
  return frame;
}

Status MemoryBus::send(const can::CanFrame& frame) {
  {
    const std::lock_guard lock(mutex_);
    if (closed_) return {StatusCode::kUnavailable, "bus closed"};
    sent_.push_back(frame);
    ++counters_.sent;
    if (loopback_) queue_.push_back(frame);
  }
  if (loopback_) ready_.notify_one();
  return Status::ok();
}

bool MemoryBus::at_end() const {
  const std::lock_guard lock(mutex_);
  return closed_ && queue_.empty();
}

CanBusCounters MemoryBus::counters() const {
  const std::lock_guard lock(mutex_);
  return counters_;
}

}  // namespace cooptraj::can_io
