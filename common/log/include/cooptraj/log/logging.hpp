#pragma once
/// @file logging.hpp
/// Logging for the app layer: spdlog set-up from a config struct, named
/// loggers sharing one set of sinks, a rate limiter for messages from hot loops
/// and thread-safe named counters for dropped / garbage input.
///
///     log::LogConfig log_config;          // usually read from the app's YAML
///     log_config.file = "edge_agent.log";
///     log::init(log_config);
///     auto logger = log::get("lidar");
///     log::RateLimiter bad_packet_limit({.max_messages = 5, .interval_ns = kNsPerSecond});
///     ...
///     counters.increment("lidar.bad_packet");
///     COOPTRAJ_WARN_LIMITED(logger, bad_packet_limit, "bad packet {}: {}", n, status.to_string());
///
/// After 5 warnings in one second the rest are counted, not printed; the next
/// warning printed says "(suppressed K similar messages)".

#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "cooptraj/common/time.hpp"

namespace cooptraj::log {

/// The accepted level names, most to least verbose.
inline constexpr std::array<std::string_view, 7> kLevelNames = {"trace", "debug",    "info", "warn",
                                                                "error", "critical", "off"};

/// Default line layout: "2024-05-01 12:00:00.123 [warn] [lidar] message".
inline constexpr const char* kDefaultPattern = "%Y-%m-%d %H:%M:%S.%e [%^%l%$] [%n] %v";

/// How the process logs. Every field has a usable default.
struct LogConfig {
  std::string level = "info";             ///< one of kLevelNames
  bool console = true;                    ///< colored lines on stderr (stdout stays free for data)
  std::filesystem::path file;             ///< log file to append to (relative to the config file); empty = none
  std::string pattern = kDefaultPattern;  ///< spdlog pattern, see spdlog's docs
  std::string flush_level = "warn";       ///< flush sinks at once from this level up (one of kLevelNames)
};

/// The spdlog level for a name in kLevelNames; nullopt for anything else.
[[nodiscard]] std::optional<spdlog::level::level_enum> parse_level(std::string_view name) noexcept;

/// Sets up the shared sinks, level and pattern, re-configures every logger
/// made by `get` so far and makes "cooptraj" the spdlog default logger. Call at
/// start-up, before other threads log. Throws cooptraj::ConfigError for an
/// unknown level name, cooptraj::IoError when the log file cannot be opened.
void init(const LogConfig& config);

/// The logger called `name`, created on first use with the shared sinks (the
/// default set-up — info level on stderr — when `init` was not called yet).
/// Thread-safe.
[[nodiscard]] std::shared_ptr<spdlog::logger> get(std::string_view name);

/// Flushes every logger (e.g. before exiting).
void flush_all();

/// Monotonic time [ns] (std::chrono::steady_clock) for rate limiting in the
/// app layer. Not comparable with message stamps.
[[nodiscard]] TimestampNs steady_now_ns() noexcept;

/// At most `max_messages` per `interval_ns`.
struct RateLimit {
  std::uint32_t max_messages = 5;
  DurationNs interval_ns = kNsPerSecond;  ///< [ns], > 0
};

/// Decides which of a stream of similar messages to emit: at most
/// `max_messages` per fixed window of `interval_ns`, starting at the first
/// message of each window; the rest are counted. The first message emitted
/// after a suppression carries the count. Time is a parameter, so it is pure
/// and testable. Not thread-safe: use one per call site and thread, or guard it.
class RateLimiter {
 public:
  struct Decision {
    bool allowed = false;          ///< emit this message
    std::uint64_t suppressed = 0;  ///< messages suppressed since the last emitted one (when allowed)
  };

  /// Throws cooptraj::ConfigError when `limit.interval_ns` <= 0.
  explicit RateLimiter(RateLimit limit = {});

  /// Whether a message at `now_ns` may be emitted. A `now_ns` before the current
  /// window (a clock step back) starts a new window.
  [[nodiscard]] Decision check(TimestampNs now_ns) noexcept;

  /// Suppressed since the last emitted message (not yet reported).
  [[nodiscard]] std::uint64_t pending_suppressed() const noexcept { return pending_; }
  /// Returns and clears the pending count, for a periodic summary line.
  [[nodiscard]] std::uint64_t take_suppressed() noexcept { return std::exchange(pending_, 0); }
  /// Suppressed over the limiter's life.
  [[nodiscard]] std::uint64_t total_suppressed() const noexcept { return total_suppressed_; }
  [[nodiscard]] const RateLimit& limit() const noexcept { return limit_; }

 private:
  RateLimit limit_;
  bool started_ = false;
  TimestampNs window_start_ns_ = 0;
  std::uint32_t emitted_in_window_ = 0;
  std::uint64_t pending_ = 0;
  std::uint64_t total_suppressed_ = 0;
};

namespace detail {

template <typename... Args>
void log_with_suppressed(spdlog::logger& logger, spdlog::level::level_enum level, std::uint64_t suppressed,
                         spdlog::format_string_t<Args...> format, Args&&... args) {
  if (suppressed == 0) {
    logger.log(level, format, std::forward<Args>(args)...);
  } else {
    logger.log(level, "{} (suppressed {} similar messages)", fmt::format(format, std::forward<Args>(args)...),
               suppressed);
  }
}

}  // namespace detail

/// A logger with its own rate limiter, for one kind of message from a hot loop.
/// Not thread-safe (see RateLimiter).
class RateLimitedLogger {
 public:
  explicit RateLimitedLogger(std::shared_ptr<spdlog::logger> logger, RateLimit limit = {})
      : logger_(std::move(logger)), limiter_(limit) {}

  /// Logs at `level` unless the limit is reached at `now_ns`. Messages below the
  /// logger's level are dropped without counting.
  template <typename... Args>
  void log(TimestampNs now_ns, spdlog::level::level_enum level, spdlog::format_string_t<Args...> format,
           Args&&... args) {
    if (!logger_->should_log(level)) return;
    const RateLimiter::Decision d = limiter_.check(now_ns);
    if (d.allowed) {
      detail::log_with_suppressed(*logger_, level, d.suppressed, format, std::forward<Args>(args)...);
    }
  }
  /// Same at warn / error level, timed by steady_now_ns().
  template <typename... Args>
  void warn(spdlog::format_string_t<Args...> format, Args&&... args) {
    log(steady_now_ns(), spdlog::level::warn, format, std::forward<Args>(args)...);
  }
  template <typename... Args>
  void error(spdlog::format_string_t<Args...> format, Args&&... args) {
    log(steady_now_ns(), spdlog::level::err, format, std::forward<Args>(args)...);
  }

  /// Logs "suppressed K similar messages" at `level` if any are pending, e.g.
  /// from a periodic status tick, so a burst that ends is still reported.
  void report_suppressed(spdlog::level::level_enum level = spdlog::level::warn);

  [[nodiscard]] RateLimiter& limiter() noexcept { return limiter_; }
  [[nodiscard]] const std::shared_ptr<spdlog::logger>& logger() const noexcept { return logger_; }

 private:
  std::shared_ptr<spdlog::logger> logger_;
  RateLimiter limiter_;
};

/// Thread-safe named counters, e.g. dropped input per reason
/// ("lidar.truncated", "gnss.bad_checksum"). Counters start at 0 on first use.
class Counters {
 public:
  /// Adds `n` to counter `key`.
  void increment(std::string_view key, std::uint64_t n = 1);
  /// Current value of `key` (0 if never incremented).
  [[nodiscard]] std::uint64_t get(std::string_view key) const;
  /// The counter `key` itself, for lock-free increments in a hot loop; the
  /// reference stays valid for the life of this object.
  [[nodiscard]] std::atomic<std::uint64_t>& counter(std::string_view key);
  /// Every counter, sorted by name.
  [[nodiscard]] std::map<std::string, std::uint64_t> snapshot() const;
  /// Sets every counter back to 0 (names are kept).
  void reset();

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::atomic<std::uint64_t>, std::less<>> counters_;
};

}  // namespace cooptraj::log

/// Logs through `logger` (a std::shared_ptr<spdlog::logger> or pointer) at
/// `level` when the RateLimiter `limiter` allows it at steady_now_ns(). The
/// arguments are formatted only when the message is emitted.
#define COOPTRAJ_LOG_LIMITED(logger, limiter, level, ...)                                                 \
  do {                                                                                                    \
    auto& cooptraj_limited_logger_ = *(logger);                                                           \
    if (cooptraj_limited_logger_.should_log(level)) {                                                     \
      const auto cooptraj_limited_decision_ = (limiter).check(::cooptraj::log::steady_now_ns());          \
      if (cooptraj_limited_decision_.allowed) {                                                           \
        ::cooptraj::log::detail::log_with_suppressed(cooptraj_limited_logger_, level,                     \
                                                     cooptraj_limited_decision_.suppressed, __VA_ARGS__); \
      }                                                                                                   \
    }                                                                                                     \
  } while (false)

#define COOPTRAJ_INFO_LIMITED(logger, limiter, ...) \
  COOPTRAJ_LOG_LIMITED(logger, limiter, ::spdlog::level::info, __VA_ARGS__)
#define COOPTRAJ_WARN_LIMITED(logger, limiter, ...) \
  COOPTRAJ_LOG_LIMITED(logger, limiter, ::spdlog::level::warn, __VA_ARGS__)
#define COOPTRAJ_ERROR_LIMITED(logger, limiter, ...) \
  COOPTRAJ_LOG_LIMITED(logger, limiter, ::spdlog::level::err, __VA_ARGS__)
