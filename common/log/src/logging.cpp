#include "cooptraj/log/logging.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace cooptraj::log {
namespace {

/// The process-wide set-up every named logger shares.
struct Setup {
  std::mutex mutex;
  bool initialized = false;
  std::vector<spdlog::sink_ptr> sinks;
  spdlog::level::level_enum level = spdlog::level::info;
  spdlog::level::level_enum flush_level = spdlog::level::warn;
};

Setup& setup() {
  static Setup instance;
  return instance;
}

std::string level_list() {
  std::string out;
  for (const auto name : kLevelNames) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

spdlog::level::level_enum level_or_throw(std::string_view name, std::string_view what) {
  const auto level = parse_level(name);
  if (!level) {
    throw ConfigError(std::string(what) + " '" + std::string(name) + "' is not one of: " + level_list());
  }
  return *level;
}

void configure(spdlog::logger& logger, const Setup& s) {
  logger.sinks() = s.sinks;
  logger.set_level(s.level);
  logger.flush_on(s.flush_level);
}

/// Caller holds s.mutex.
void ensure_default_setup(Setup& s) {
  if (s.initialized) return;
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_pattern(kDefaultPattern);
  s.sinks = {console};
  s.initialized = true;
}

/// Caller holds s.mutex.
std::shared_ptr<spdlog::logger> get_locked(Setup& s, const std::string& name) {
  if (auto existing = spdlog::get(name)) return existing;
  ensure_default_setup(s);
  auto logger = std::make_shared<spdlog::logger>(name, s.sinks.begin(), s.sinks.end());
  configure(*logger, s);
  spdlog::register_logger(logger);
  return logger;
}

}  // namespace

std::optional<spdlog::level::level_enum> parse_level(std::string_view name) noexcept {
  static constexpr std::array<spdlog::level::level_enum, kLevelNames.size()> kLevels = {
      spdlog::level::trace, spdlog::level::debug,    spdlog::level::info, spdlog::level::warn,
      spdlog::level::err,   spdlog::level::critical, spdlog::level::off};
  const auto it = std::find(kLevelNames.begin(), kLevelNames.end(), name);
  if (it == kLevelNames.end()) return std::nullopt;
  return kLevels[static_cast<std::size_t>(it - kLevelNames.begin())];
}

void init(const LogConfig& config) {
  const auto level = level_or_throw(config.level, "log level");
  const auto flush_level = level_or_throw(config.flush_level, "log flush level");

  std::vector<spdlog::sink_ptr> sinks;
  if (config.console) sinks.push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  if (!config.file.empty()) {
    try {
      sinks.push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(config.file.string(), false));
    } catch (const spdlog::spdlog_ex& e) {
      throw IoError("cannot open log file '" + config.file.string() + "': " + e.what());
    }
  }
  for (const auto& sink : sinks) sink->set_pattern(config.pattern);

  Setup& s = setup();
  const std::lock_guard lock(s.mutex);
  s.sinks = std::move(sinks);
  s.level = level;
  s.flush_level = flush_level;
  s.initialized = true;
  spdlog::apply_all([&](const std::shared_ptr<spdlog::logger>& logger) { configure(*logger, s); });
  spdlog::set_default_logger(get_locked(s, "cooptraj"));
}

std::shared_ptr<spdlog::logger> get(std::string_view name) {
  Setup& s = setup();
  const std::lock_guard lock(s.mutex);
  return get_locked(s, std::string(name));
}

void flush_all() {
  spdlog::apply_all([](const std::shared_ptr<spdlog::logger>& logger) { logger->flush(); });
}

TimestampNs steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ------------------------------------------------------------- RateLimiter --

RateLimiter::RateLimiter(RateLimit limit) : limit_(limit) {
  if (limit_.interval_ns <= 0) {
    throw ConfigError("rate limit interval must be > 0 ns, got " + std::to_string(limit_.interval_ns));
  }
}

RateLimiter::Decision RateLimiter::check(TimestampNs now_ns) noexcept {
  // now < start is tested first, so the difference below is never negative.
  const bool new_window = !started_ || now_ns < window_start_ns_ || now_ns - window_start_ns_ >= limit_.interval_ns;
  if (new_window) {
    started_ = true;
    window_start_ns_ = now_ns;
    emitted_in_window_ = 0;
  }
  if (emitted_in_window_ < limit_.max_messages) {
    ++emitted_in_window_;
    return {true, std::exchange(pending_, 0)};
  }
  ++pending_;
  ++total_suppressed_;
  return {false, 0};
}

void RateLimitedLogger::report_suppressed(spdlog::level::level_enum level) {
  const std::uint64_t suppressed = limiter_.take_suppressed();
  if (suppressed > 0) logger_->log(level, "suppressed {} similar messages", suppressed);
}

// ---------------------------------------------------------------- Counters --

void Counters::increment(std::string_view key, std::uint64_t n) {
  counter(key).fetch_add(n, std::memory_order_relaxed);
}

std::uint64_t Counters::get(std::string_view key) const {
  const std::lock_guard lock(mutex_);
  const auto it = counters_.find(key);
  return it == counters_.end() ? 0 : it->second.load(std::memory_order_relaxed);
}

std::atomic<std::uint64_t>& Counters::counter(std::string_view key) {
  const std::lock_guard lock(mutex_);
  auto it = counters_.find(key);
  if (it == counters_.end()) it = counters_.try_emplace(std::string(key), 0).first;
  return it->second;
}

std::map<std::string, std::uint64_t> Counters::snapshot() const {
  const std::lock_guard lock(mutex_);
  std::map<std::string, std::uint64_t> out;
  for (const auto& [key, value] : counters_) out.emplace(key, value.load(std::memory_order_relaxed));
  return out;
}

void Counters::reset() {
  const std::lock_guard lock(mutex_);
  for (auto& [key, value] : counters_) value.store(0, std::memory_order_relaxed);
}

}  // namespace cooptraj::log
