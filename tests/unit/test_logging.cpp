#include "cooptraj/log/logging.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace {

namespace log = cooptraj::log;
using cooptraj::kNsPerSecond;

/// An unregistered logger that writes bare messages ("%v") into `out`.
std::shared_ptr<spdlog::logger> memory_logger(std::ostringstream& out) {
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  sink->set_pattern("%v");
  auto logger = std::make_shared<spdlog::logger>("memory", sink);
  logger->set_level(spdlog::level::trace);
  return logger;
}

std::vector<std::string> lines(const std::ostringstream& out) {
  std::vector<std::string> result;
  std::istringstream in(out.str());
  for (std::string line; std::getline(in, line);) result.push_back(line);
  return result;
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("cooptraj_test_logging_" + std::to_string(::getpid()) + "_" + name);
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A LogConfig without console output, writing to `file` (none when empty).
log::LogConfig quiet_config(const std::string& file = {}) {
  log::LogConfig config;
  config.console = false;
  config.file = file;
  return config;
}

// ------------------------------------------------------------------- setup --

TEST(Log, ParsesOnlyKnownLevelNames) {
  EXPECT_EQ(log::parse_level("trace"), spdlog::level::trace);
  EXPECT_EQ(log::parse_level("warn"), spdlog::level::warn);
  EXPECT_EQ(log::parse_level("error"), spdlog::level::err);
  EXPECT_EQ(log::parse_level("off"), spdlog::level::off);
  EXPECT_FALSE(log::parse_level("warning").has_value());
  EXPECT_FALSE(log::parse_level("INFO").has_value());
  EXPECT_FALSE(log::parse_level("").has_value());
}

TEST(Log, InitRejectsUnknownLevelListingValidOnes) {
  try {
    log::LogConfig config;
    config.level = "loud";
    log::init(config);
    FAIL() << "expected a ConfigError";
  } catch (const cooptraj::ConfigError& e) {
    EXPECT_STREQ(e.what(), "log level 'loud' is not one of: trace, debug, info, warn, error, critical, off");
  }
}

TEST(Log, InitFailsWhenFileCannotBeOpened) {
  const auto blocker = temp_path("blocker");
  std::ofstream(blocker) << "a regular file";
  // A path below a regular file cannot be created.
  EXPECT_THROW(log::init(quiet_config((blocker / "x.log").string())), cooptraj::IoError);
  std::filesystem::remove(blocker);
}

TEST(Log, NamedLoggersShareTheFileSinkAndLevel) {
  const auto path = temp_path("shared.log");
  const auto early = log::get("test_early");  // made before init: re-configured by it
  log::LogConfig config = quiet_config(path.string());
  config.level = "debug";
  config.pattern = "[%l] [%n] %v";
  log::init(config);
  const auto lidar = log::get("test_lidar");
  EXPECT_EQ(lidar, log::get("test_lidar"));
  lidar->debug("hello {}", 42);
  lidar->trace("below the level");
  early->info("early logger");
  spdlog::info("default logger");
  log::flush_all();

  const std::string text = read_file(path);
  EXPECT_NE(text.find("[debug] [test_lidar] hello 42\n"), std::string::npos) << text;
  EXPECT_NE(text.find("[info] [test_early] early logger\n"), std::string::npos) << text;
  EXPECT_NE(text.find("[info] [cooptraj] default logger\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("below the level"), std::string::npos) << text;

  log::init(quiet_config());  // release the file
  std::filesystem::remove(path);
}

TEST(Log, DefaultPatternHasTimeLevelAndName) {
  const auto path = temp_path("pattern.log");
  log::init(quiet_config(path.string()));
  log::get("test_pattern")->warn("careful");
  log::flush_all();
  const std::string text = read_file(path);
  // "2024-05-01 12:00:00.123 [warning] [test_pattern] careful"
  EXPECT_EQ(text.size(), std::string("2024-05-01 12:00:00.123 [warning] [test_pattern] careful\n").size()) << text;
  EXPECT_NE(text.find(" [warning] [test_pattern] careful"), std::string::npos) << text;
  log::init(quiet_config());
  std::filesystem::remove(path);
}

// ------------------------------------------------------------- RateLimiter --

TEST(RateLimiter, AllowsBurstThenSuppressesAndCountsTheRest) {
  log::RateLimiter limiter({.max_messages = 3, .interval_ns = kNsPerSecond});
  for (cooptraj::TimestampNs t_ns = 0; t_ns < 3000; t_ns += 1000) {
    const auto d = limiter.check(t_ns);
    EXPECT_TRUE(d.allowed);
    EXPECT_EQ(d.suppressed, 0U);
  }
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(limiter.check(500'000'000).allowed);
  EXPECT_EQ(limiter.pending_suppressed(), 4U);

  const auto next = limiter.check(kNsPerSecond);  // a new window
  EXPECT_TRUE(next.allowed);
  EXPECT_EQ(next.suppressed, 4U);  // the summary rides on this message
  EXPECT_EQ(limiter.pending_suppressed(), 0U);
  EXPECT_EQ(limiter.total_suppressed(), 4U);
}

TEST(RateLimiter, WindowStartsAtFirstMessageOfEachWindow) {
  log::RateLimiter limiter({.max_messages = 1, .interval_ns = 100});
  EXPECT_TRUE(limiter.check(50).allowed);
  EXPECT_FALSE(limiter.check(149).allowed);  // still in [50, 150)
  EXPECT_TRUE(limiter.check(150).allowed);
  EXPECT_FALSE(limiter.check(200).allowed);
  EXPECT_TRUE(limiter.check(10'000).allowed);
}

TEST(RateLimiter, ClockStepBackStartsANewWindow) {
  log::RateLimiter limiter({.max_messages = 1, .interval_ns = kNsPerSecond});
  EXPECT_TRUE(limiter.check(5 * kNsPerSecond).allowed);
  EXPECT_FALSE(limiter.check(5 * kNsPerSecond).allowed);
  const auto d = limiter.check(kNsPerSecond);
  EXPECT_TRUE(d.allowed);
  EXPECT_EQ(d.suppressed, 1U);
}

TEST(RateLimiter, TakeSuppressedReportsOnce) {
  log::RateLimiter limiter({.max_messages = 0, .interval_ns = kNsPerSecond});
  EXPECT_FALSE(limiter.check(0).allowed);
  EXPECT_FALSE(limiter.check(1).allowed);
  EXPECT_EQ(limiter.take_suppressed(), 2U);
  EXPECT_EQ(limiter.take_suppressed(), 0U);
  EXPECT_EQ(limiter.total_suppressed(), 2U);
}

TEST(RateLimiter, RejectsNonPositiveInterval) {
  EXPECT_THROW(log::RateLimiter({.max_messages = 1, .interval_ns = 0}), cooptraj::ConfigError);
}

// ------------------------------------------------------- RateLimitedLogger --

TEST(RateLimitedLogger, AppendsSuppressedCountToNextMessage) {
  std::ostringstream out;
  log::RateLimitedLogger limited(memory_logger(out), {.max_messages = 2, .interval_ns = 1000});
  for (int n = 1; n <= 4; ++n) limited.log(0, spdlog::level::warn, "bad packet {}", n);
  limited.log(1000, spdlog::level::warn, "bad packet {}", 5);
  EXPECT_EQ(lines(out),
            (std::vector<std::string>{"bad packet 1", "bad packet 2", "bad packet 5 (suppressed 2 similar messages)"}));
}

TEST(RateLimitedLogger, MessagesBelowLevelAreNotCounted) {
  std::ostringstream out;
  auto logger = memory_logger(out);
  logger->set_level(spdlog::level::err);
  log::RateLimitedLogger limited(logger, {.max_messages = 1, .interval_ns = 1000});
  for (int i = 0; i < 5; ++i) limited.log(0, spdlog::level::warn, "quiet {}", i);
  EXPECT_TRUE(out.str().empty());
  EXPECT_EQ(limited.limiter().pending_suppressed(), 0U);
}

TEST(RateLimitedLogger, ReportSuppressedEmitsOneSummary) {
  std::ostringstream out;
  log::RateLimitedLogger limited(memory_logger(out), {.max_messages = 1, .interval_ns = 1000});
  for (int i = 0; i < 4; ++i) limited.log(0, spdlog::level::err, "garbage");
  limited.report_suppressed();
  limited.report_suppressed();  // nothing pending any more
  EXPECT_EQ(lines(out), (std::vector<std::string>{"garbage", "suppressed 3 similar messages"}));
}

TEST(RateLimitedLogger, MacroFormatsOnlyEmittedMessages) {
  std::ostringstream out;
  const auto logger = memory_logger(out);
  log::RateLimiter limiter({.max_messages = 3, .interval_ns = 3600 * kNsPerSecond});
  int formatted = 0;
  const auto expensive = [&](int n) {
    ++formatted;
    return n * 10;
  };
  for (int n = 0; n < 10; ++n) COOPTRAJ_WARN_LIMITED(logger, limiter, "bad packet {}", expensive(n));
  EXPECT_EQ(lines(out), (std::vector<std::string>{"bad packet 0", "bad packet 10", "bad packet 20"}));
  EXPECT_EQ(formatted, 3);
  EXPECT_EQ(limiter.pending_suppressed(), 7U);
}

// ---------------------------------------------------------------- Counters --

TEST(Counters, IncrementGetAndSnapshot) {
  log::Counters counters;
  EXPECT_EQ(counters.get("lidar.truncated"), 0U);
  counters.increment("lidar.truncated");
  counters.increment("lidar.truncated", 5);
  counters.increment("gnss.bad_checksum");
  EXPECT_EQ(counters.get("lidar.truncated"), 6U);
  EXPECT_EQ(counters.snapshot(),
            (std::map<std::string, std::uint64_t>{{"gnss.bad_checksum", 1}, {"lidar.truncated", 6}}));
}

TEST(Counters, CountExactlyUnderTwoThreads) {
  log::Counters counters;
  constexpr int kPerThread = 100'000;
  const auto work = [&](const std::string& own) {
    std::atomic<std::uint64_t>& fast = counters.counter("fast");
    for (int i = 0; i < kPerThread; ++i) {
      counters.increment("shared");
      counters.increment(own);
      fast.fetch_add(1, std::memory_order_relaxed);
    }
  };
  std::thread a(work, "a");
  std::thread b(work, "b");
  a.join();
  b.join();
  EXPECT_EQ(counters.get("shared"), 2U * kPerThread);
  EXPECT_EQ(counters.get("fast"), 2U * kPerThread);
  EXPECT_EQ(counters.get("a"), std::uint64_t{kPerThread});
  EXPECT_EQ(counters.get("b"), std::uint64_t{kPerThread});
  EXPECT_EQ(counters.snapshot().size(), 4U);
}

TEST(Counters, ResetKeepsNames) {
  log::Counters counters;
  counters.increment("x", 3);
  counters.reset();
  EXPECT_EQ(counters.snapshot(), (std::map<std::string, std::uint64_t>{{"x", 0}}));
}

}  // namespace
