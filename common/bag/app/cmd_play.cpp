// cooptraj-bag play: publish a bag's raw CDR samples again with RawPublisher.

#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>

#include "bag_app.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/bag/player.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::bag_app {
namespace {

struct PlayCliOptions {
  std::string bag;
  DdsOptions dds;
  double rate = 1.0;
  bool fast = false;
  bool loop = false;
  double start_offset_s = 0.0;
  double duration_s = -1.0;           ///< < 0 = to the end
  std::int64_t begin_ns = -1;         ///< < 0 = unset
  std::int64_t end_ns = -1;
  std::vector<std::string> topics;
  std::vector<std::string> exclude;
  std::vector<std::string> remap;
  bool start_paused = false;
  std::uint32_t step_count = 0;
  bool rewrite_stamps = false;
  double wait_for_subscribers_s = 2.0;
  int linger_ms = 500;
};

/// Publishes on one RawPublisher per played topic.
class DdsSink final : public bag::PlaybackSink {
 public:
  explicit DdsSink(std::map<std::string, std::unique_ptr<dds::RawPublisher>> publishers)
      : publishers_(std::move(publishers)) {}
  Status publish(const std::string& topic, const bag::StoredMessage& message, TimestampNs source_stamp_ns) override {
    const auto it = publishers_.find(bag::dds_topic_name(topic));
    if (it == publishers_.end()) return {StatusCode::kNotFound, "no publisher for " + topic};
    return it->second->publish(message.cdr, source_stamp_ns);
  }
  [[nodiscard]] const std::map<std::string, std::unique_ptr<dds::RawPublisher>>& publishers() const {
    return publishers_;
  }

 private:
  std::map<std::string, std::unique_ptr<dds::RawPublisher>> publishers_;
};

/// Keys on a terminal: space pauses/resumes, s steps one message, q quits.
class KeyReader {
 public:
  explicit KeyReader(bag::PlaybackControl& control) : control_(control) {
    if (::isatty(STDIN_FILENO) == 0 || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
    termios raw = saved_;
    raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
    ::tcsetattr(STDIN_FILENO, TCSANOW, &raw);
    active_ = true;
    thread_ = std::thread([this] { loop(); });
  }
  ~KeyReader() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
    if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
  }
  KeyReader(const KeyReader&) = delete;
  KeyReader& operator=(const KeyReader&) = delete;

 private:
  void loop() {
    while (!done_ && !control_.stop) {
      pollfd p{STDIN_FILENO, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      char c = 0;
      if (::read(STDIN_FILENO, &c, 1) != 1) return;
      if (c == ' ') control_.paused = !control_.paused;
      if (c == 's') control_.steps.fetch_add(1);
      if (c == 'q') control_.stop = true;
    }
  }
  bag::PlaybackControl& control_;
  termios saved_{};
  bool active_ = false;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

int run_play(const PlayCliOptions& o) {
  auto logger = log::get("bag");
  app::StopSignal::install();
  if (o.rate <= 0.0 && !o.fast) throw ConfigError("play: --rate must be > 0 (use --fast for as fast as possible)");
  bag::PlayOptions options;
  options.rate = o.rate;
  options.as_fast_as_possible = o.fast;
  options.loop = o.loop;
  options.window.start_offset_ns = from_seconds(o.start_offset_s);
  if (o.duration_s >= 0.0) options.window.duration_ns = from_seconds(o.duration_s);
  if (o.begin_ns >= 0) options.window.begin_ns = o.begin_ns;
  if (o.end_ns >= 0) options.window.end_ns = o.end_ns;
  options.filter.allow = o.topics;
  options.filter.deny = o.exclude;
  for (const std::string& r : o.remap) {
    auto parsed = bag::parse_remap(r);
    if (!parsed) throw ConfigError("play: --remap " + parsed.status().message());
    options.filter.remap.push_back(parsed.value());
  }
  options.start_paused = o.start_paused;
  options.step_count = o.step_count;
  options.rewrite_stamps = o.rewrite_stamps;
  const dds::QosProfile qos = dds::parse_qos_profile(o.dds.qos);

  const bag::BagReader reader(o.bag);
  for (const std::string& p : reader.problems()) logger->warn("{}", p);

  auto participant = dds::Participant::create(participant_config(o.dds, "cooptraj_bag_play"));
  std::map<std::string, std::unique_ptr<dds::RawPublisher>> publishers;
  std::vector<std::string> skipped;
  for (const bag::TopicStats& t : reader.topic_stats()) {
    if (t.message_count == 0 || !bag::topic_selected(options.filter, t.topic.name)) continue;
    const auto type = dds::message_type_from_name(t.topic.type);
    if (!type) {
      logger->error("{}: topic {} has unknown type '{}'; it is not played", o.bag, t.topic.name, t.topic.type);
      skipped.push_back(t.topic.name);
      continue;
    }
    const std::string out = bag::dds_topic_name(bag::remapped_topic(options.filter, t.topic.name));
    if (publishers.count(out) == 0) {
      publishers[out] = std::make_unique<dds::RawPublisher>(*participant, *type, out, qos);
    }
  }
  for (const std::string& s : skipped) options.filter.deny.push_back(s);
  if (publishers.empty()) throw ConfigError("play: " + o.bag + ": no playable topic selected");
  DdsSink sink(std::move(publishers));

  // Late joiners miss volatile samples: give subscribers a moment to match.
  const TimestampNs wait_until = log::steady_now_ns() + from_seconds(o.wait_for_subscribers_s);
  auto all_matched = [&] {
    for (const auto& [name, p] : sink.publishers()) {
      if (p->matched_readers() == 0) return false;
    }
    return true;
  };
  while (!all_matched() && log::steady_now_ns() < wait_until && !app::StopSignal::requested()) {
    app::StopSignal::sleep_for(std::chrono::milliseconds(10));
  }

  bag::PlaybackControl control;
  bag::SteadyTimer timer;
  KeyReader keys(control);
  std::thread stop_watch([&] {
    while (!control.stop) {
      if (app::StopSignal::requested()) control.stop = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  Result<bag::PlayStats> result = bag::play(reader, options, sink, timer, control);
  control.stop = true;
  stop_watch.join();
  if (!result) throw ConfigError("play: " + o.bag + ": " + result.status().message());
  const bag::PlayStats& stats = result.value();
  // Reliable writers deliver what is queued before they go.
  std::this_thread::sleep_for(std::chrono::milliseconds(o.linger_ms));
  std::printf("published %" PRIu64 " messages (%" PRIu64 " publish errors, %" PRIu64
              " read errors); timing deviation p50 %.1f us, p99 %.1f us\n",
              stats.published, stats.publish_errors, stats.read_errors,
              static_cast<double>(stats.lateness_quantile_ns(0.5)) / 1e3,
              static_cast<double>(stats.lateness_quantile_ns(0.99)) / 1e3);
  std::fflush(stdout);
  if (!stats.last_error.empty()) logger->warn("last error: {}", stats.last_error);
  return stats.publish_errors == 0 && stats.read_errors == 0 ? exit_code::kOk : exit_code::kFailure;
}

}  // namespace

Action add_play_command(CLI::App& parent) {
  auto o = std::make_shared<PlayCliOptions>();
  CLI::App* cmd = parent.add_subcommand("play", "Replay a bag with RawPublisher on either DDS vendor");
  cmd->add_option("bag", o->bag, "Bag directory or .db3 file")->required();
  add_dds_options(*cmd, o->dds);
  cmd->add_option("--rate", o->rate, "Time scale of the recorded schedule (2 = twice as fast)")
      ->capture_default_str()
      ->check(app::finite_above(0.0, 1e6));
  cmd->add_flag("--fast", o->fast, "As fast as possible, ignoring the recorded timing");
  cmd->add_flag("--loop", o->loop, "Start again at the end until stopped");
  cmd->add_option("--start-offset", o->start_offset_s, "Start this many seconds after the bag's first message")
      ->check(app::finite_number(0.0, 1e9));
  cmd->add_option("--duration", o->duration_s, "Play this many seconds of the bag")->check(app::finite_number(0.0, 1e9));
  cmd->add_option("--begin", o->begin_ns, "Absolute start [ns since epoch, receive time]");
  cmd->add_option("--end", o->end_ns, "Absolute end [ns since epoch, receive time], inclusive");
  cmd->add_option("--topics", o->topics, "Play only these topics")->delimiter(',');
  cmd->add_option("--exclude", o->exclude, "Do not play these topics")->delimiter(',');
  cmd->add_option("--remap", o->remap, "Publish OLD under NEW: OLD:=NEW (repeatable)");
  cmd->add_flag("--start-paused", o->start_paused, "Start paused (terminal keys: space resume/pause, s step, q quit)");
  cmd->add_option("--step-count", o->step_count, "With --start-paused: step this many messages, then stop");
  cmd->add_flag("--rewrite-stamps", o->rewrite_stamps, "Publish with source time = now instead of the recorded one");
  cmd->add_option("--wait-for-subscribers", o->wait_for_subscribers_s,
                  "Wait up to this many seconds for every topic to have a subscriber")->capture_default_str();
  cmd->add_option("--linger-ms", o->linger_ms, "Keep the writers this long after the last message [ms]")
      ->capture_default_str();
  return [o] { return run_play(*o); };
}

}  // namespace cooptraj::bag_app
