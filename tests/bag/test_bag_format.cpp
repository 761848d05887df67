// The pure part of cooptraj-bag: metadata.yaml text, QoS YAML, split policy,
// topic filters, time windows and the player's schedule (with a fake timer).

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <unistd.h>

#include "cooptraj/bag/format.hpp"
#include "cooptraj/bag/player.hpp"
#include "cooptraj/bag/playback.hpp"
#include "cooptraj/bag/storage.hpp"

namespace cooptraj::bag {
namespace {

BagMetadata sample_metadata() {
  BagMetadata m;
  m.duration_ns = 2'500'000'000;
  m.starting_time_ns = 1'700'000'000'000'000'000;
  m.message_count = 7;
  m.topics_with_message_count.push_back(
      {TopicInfo{"cooptraj/tracks", "cooptraj_msgs/msg/TrackArray", "cdr", offered_qos_profiles_yaml({})}, 4});
  m.topics_with_message_count.push_back(
      {TopicInfo{"cooptraj/ego_state", "cooptraj_msgs/msg/EgoState", "cdr", offered_qos_profiles_yaml({false, 10})}, 3});
  m.relative_file_paths = {"run_0.db3", "run_1.db3"};
  m.files = {{"run_0.db3", 1'700'000'000'000'000'000, 1'000'000'000, 5},
             {"run_1.db3", 1'700'000'001'500'000'000, 1'000'000'000, 2}};
  return m;
}

TEST(BagMetadataYaml, RoundTripsEveryField) {
  const BagMetadata m = sample_metadata();
  const std::string text = to_metadata_yaml(m);
  Result<BagMetadata> parsed = parse_metadata_yaml(text);
  ASSERT_TRUE(parsed.is_ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->version, 5);
  EXPECT_EQ(parsed->storage_identifier, "sqlite3");
  EXPECT_EQ(parsed->duration_ns, m.duration_ns);
  EXPECT_EQ(parsed->starting_time_ns, m.starting_time_ns);
  EXPECT_EQ(parsed->message_count, 7U);
  ASSERT_EQ(parsed->topics_with_message_count.size(), 2U);
  EXPECT_EQ(parsed->topics_with_message_count[1].topic.name, "cooptraj/ego_state");
  EXPECT_EQ(parsed->topics_with_message_count[1].topic.offered_qos_profiles,
            m.topics_with_message_count[1].topic.offered_qos_profiles);
  EXPECT_EQ(parsed->topics_with_message_count[0].message_count, 4U);
  EXPECT_EQ(parsed->relative_file_paths, m.relative_file_paths);
  ASSERT_EQ(parsed->files.size(), 2U);
  EXPECT_EQ(parsed->files[1].starting_time_ns, m.files[1].starting_time_ns);
  EXPECT_EQ(parsed->files[1].message_count, 2U);
  EXPECT_TRUE(compare_metadata(*parsed, m).empty());
}

TEST(BagMetadataYaml, UsesRosbag2FieldNames) {
  const std::string text = to_metadata_yaml(sample_metadata());
  for (const char* key : {"rosbag2_bagfile_information:", "version: 5", "storage_identifier: sqlite3",
                          "nanoseconds:", "nanoseconds_since_epoch:", "message_count:", "topics_with_message_count:",
                          "topic_metadata:", "serialization_format: cdr", "offered_qos_profiles:",
                          "compression_format:", "compression_mode:", "relative_file_paths:", "files:"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
}

TEST(BagMetadataYaml, MissingKeyIsNamed) {
  std::string text = to_metadata_yaml(sample_metadata());
  text.replace(text.find("message_count: 7"), 16, "message_cnt: 7");
  Result<BagMetadata> parsed = parse_metadata_yaml(text);
  ASSERT_FALSE(parsed.is_ok());
  EXPECT_NE(parsed.status().message().find("'message_count'"), std::string::npos) << parsed.status().message();
  EXPECT_FALSE(parse_metadata_yaml("{ [ not yaml").is_ok());
  EXPECT_FALSE(parse_metadata_yaml("just a string").is_ok());
}

TEST(BagMetadataYaml, ComparisonReportsCountAndTopicDifferences) {
  BagMetadata claimed = sample_metadata();
  BagMetadata actual = sample_metadata();
  actual.message_count = 9;
  actual.topics_with_message_count[0].message_count = 6;
  actual.topics_with_message_count.push_back({TopicInfo{"cooptraj/new", "cooptraj_msgs/msg/AgentStatus", "cdr", ""}, 0});
  const auto diffs = compare_metadata(claimed, actual);
  ASSERT_EQ(diffs.size(), 3U);
  EXPECT_NE(diffs[0].find("says 7"), std::string::npos);
  EXPECT_NE(diffs[1].find("cooptraj/tracks"), std::string::npos);
  EXPECT_NE(diffs[2].find("cooptraj/new"), std::string::npos);
}

TEST(BagQosYaml, DescribesReliabilityDurabilityAndDepth) {
  const std::string reliable = offered_qos_profiles_yaml({true, 100, false, 2 * kNsPerSecond});
  EXPECT_EQ(reliable.rfind("- history: 1\n  depth: 100\n  reliability: 1\n  durability: 2\n", 0), 0U) << reliable;
  EXPECT_NE(reliable.find("liveliness_lease_duration:\n    sec: 2\n    nsec: 0"), std::string::npos);
  const std::string best_effort = offered_qos_profiles_yaml({false, 10, true, 0});
  EXPECT_NE(best_effort.find("reliability: 2"), std::string::npos);
  EXPECT_NE(best_effort.find("durability: 1"), std::string::npos);
  EXPECT_NE(best_effort.find("sec: 9223372036\n    nsec: 854775807\n  avoid"), std::string::npos);
}

TEST(BagQosYaml, KeepAllIsRmwHistoryTwoWithoutDepth) {
  const std::string keep_all = offered_qos_profiles_yaml({true, 100, false, 2 * kNsPerSecond, true});
  EXPECT_EQ(keep_all.rfind("- history: 2\n  depth: 0\n  reliability: 1\n", 0), 0U) << keep_all;
}

TEST(BagSplitPolicy, SplitsOnSizeOrDurationButNeverAnEmptyFile) {
  const SplitPolicy size_only{1000, 0};
  EXPECT_FALSE(should_split(size_only, 5000, 0, 0, 0));
  EXPECT_FALSE(should_split(size_only, 999, 3, 0, 10));
  EXPECT_TRUE(should_split(size_only, 1000, 3, 0, 10));
  const SplitPolicy duration_only{0, kNsPerSecond};
  EXPECT_FALSE(should_split(duration_only, 1 << 30, 3, 100, 100 + kNsPerSecond - 1));
  EXPECT_TRUE(should_split(duration_only, 0, 3, 100, 100 + kNsPerSecond));
  EXPECT_FALSE(should_split(SplitPolicy{}, 1ULL << 40, 1'000'000, 0, 1'000'000 * kNsPerSecond));
  EXPECT_EQ(storage_file_name("run", 12), "run_12.db3");
}

TEST(BagSummary, RateIsMessagesPerSecondBetweenFirstAndLast) {
  TopicSummary t{"t", "x", 11, 0, 2 * kNsPerSecond};
  EXPECT_DOUBLE_EQ(t.rate_hz(), 5.0);
  EXPECT_DOUBLE_EQ((TopicSummary{"t", "x", 1, 5, 5}).rate_hz(), 0.0);
  EXPECT_EQ(format_utc(1'700'000'000'123'456'789LL), "2023-11-14 22:13:20.123456789 UTC");
}

TEST(BagTopicFilter, DenyWinsAndRemapRenames) {
  TopicFilter f;
  EXPECT_TRUE(topic_selected(f, "a"));
  f.allow = {"a", "b"};
  f.deny = {"b"};
  EXPECT_TRUE(topic_selected(f, "a"));
  EXPECT_FALSE(topic_selected(f, "b"));
  EXPECT_FALSE(topic_selected(f, "c"));
  auto r = parse_remap("cooptraj/tracks:=replay/tracks");
  ASSERT_TRUE(r.is_ok());
  f.remap.push_back(r.value());
  EXPECT_EQ(remapped_topic(f, "cooptraj/tracks"), "replay/tracks");
  EXPECT_EQ(remapped_topic(f, "a"), "a");
  EXPECT_FALSE(parse_remap("no-separator").is_ok());
  EXPECT_FALSE(parse_remap(":=x").is_ok());
  EXPECT_FALSE(parse_remap("x:=").is_ok());
}

TEST(BagTimeWindow, RelativeAndAbsoluteLimitsIntersect) {
  const TimestampNs start = 1000 * kNsPerSecond;
  const TimestampNs end = start + 10 * kNsPerSecond;
  auto w = resolve_window(start, end, {});
  ASSERT_TRUE(w.is_ok());
  EXPECT_EQ(w->begin_ns, start);
  EXPECT_EQ(w->end_ns, end);
  w = resolve_window(start, end, {2 * kNsPerSecond, 3 * kNsPerSecond, std::nullopt, std::nullopt});
  ASSERT_TRUE(w.is_ok());
  EXPECT_EQ(w->begin_ns, start + 2 * kNsPerSecond);
  EXPECT_EQ(w->end_ns, start + 5 * kNsPerSecond);
  w = resolve_window(start, end, {0, std::nullopt, start + 4 * kNsPerSecond, start + 6 * kNsPerSecond});
  ASSERT_TRUE(w.is_ok());
  EXPECT_EQ(w->begin_ns, start + 4 * kNsPerSecond);
  EXPECT_EQ(w->end_ns, start + 6 * kNsPerSecond);
  EXPECT_FALSE(resolve_window(start, end, {11 * kNsPerSecond, std::nullopt, std::nullopt, std::nullopt}).is_ok());
  EXPECT_FALSE(resolve_window(start, end, {-1, std::nullopt, std::nullopt, std::nullopt}).is_ok());
}

TEST(BagPlaybackClock, ScalesOffsetsByRate) {
  PlaybackClock clock(2.0, 1000, 50);
  EXPECT_EQ(clock.due_ns(1000), 50);
  EXPECT_EQ(clock.due_ns(3000), 1050);
  clock.rebase(3000, 10'000);
  EXPECT_EQ(clock.due_ns(5000), 11'000);
  PlaybackClock fast(0.0, 1000, 50);
  EXPECT_TRUE(fast.as_fast_as_possible());
  EXPECT_EQ(fast.due_ns(1'000'000), 50);
}

// ---- player with a fake timer: time moves only when the player sleeps ----------

class FakeTimer final : public PlaybackTimer {
 public:
  TimestampNs now_ns() override { return now_; }
  void sleep_until_ns(TimestampNs deadline_ns) override { now_ = std::max(now_, deadline_ns); }
  TimestampNs wall_now_ns() override { return 5'000'000'000'000'000'000 + now_; }
  TimestampNs now_ = 1'000'000;
};

struct Published {
  std::string topic;
  TimestampNs at_ns;
  TimestampNs source_ns;
  std::vector<std::uint8_t> cdr;
};

class RecordingSink final : public PlaybackSink {
 public:
  explicit RecordingSink(FakeTimer& timer) : timer_(timer) {}
  Status publish(const std::string& topic, const StoredMessage& m, TimestampNs source) override {
    out.push_back({topic, timer_.now_, source, m.cdr});
    return Status::ok();
  }
  std::vector<Published> out;

 private:
  FakeTimer& timer_;
};

/// A bag with `n` messages 100 ms apart alternating between two topics.
class PlayerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("cooptraj_bag_player_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    BagWriter writer(dir_);
    const std::size_t a = writer.add_topic({"a", "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
    const std::size_t b = writer.add_topic({"b", "cooptraj_msgs/msg/EgoState", "cdr", ""}).value();
    for (int i = 0; i < 10; ++i) {
      const std::vector<std::uint8_t> cdr{0, 1, 0, 0, static_cast<std::uint8_t>(i)};
      ASSERT_TRUE(writer.write(i % 2 == 0 ? a : b, kStart + i * 100 * kNsPerMs, 42 + i, "", cdr).is_ok());
    }
    ASSERT_TRUE(writer.close().is_ok());
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static constexpr TimestampNs kStart = 1'700'000'000'000'000'000;
  std::filesystem::path dir_;
};

TEST_F(PlayerTest, KeepsRecordedScheduleScaledByRate) {
  BagReader reader(dir_);
  FakeTimer timer;
  RecordingSink sink(timer);
  PlaybackControl control;
  PlayOptions options;
  options.rate = 2.0;
  auto stats = play(reader, options, sink, timer, control);
  ASSERT_TRUE(stats.is_ok()) << stats.status().to_string();
  ASSERT_EQ(sink.out.size(), 10U);
  for (std::size_t i = 0; i < sink.out.size(); ++i) {
    EXPECT_EQ(sink.out[i].at_ns - sink.out[0].at_ns, static_cast<TimestampNs>(i) * 50 * kNsPerMs) << i;
    EXPECT_EQ(sink.out[i].cdr.back(), i);
    EXPECT_EQ(sink.out[i].source_ns, 42 + static_cast<TimestampNs>(i));
  }
  EXPECT_EQ(stats->published, 10U);
  EXPECT_EQ(stats->lateness_quantile_ns(0.99), 0);
}

TEST_F(PlayerTest, WindowFilterRemapLoopAndRewrittenStamps) {
  BagReader reader(dir_);
  FakeTimer timer;
  RecordingSink sink(timer);
  PlaybackControl control;
  PlayOptions options;
  options.as_fast_as_possible = true;
  options.window.start_offset_ns = 200 * kNsPerMs;  // messages 2..9
  options.window.duration_ns = 400 * kNsPerMs;      // messages 2..6
  options.filter.deny = {"b"};                      // 2, 4, 6
  options.filter.remap = {{"a", "replay/a"}};
  options.rewrite_stamps = true;
  auto stats = play(reader, options, sink, timer, control);
  ASSERT_TRUE(stats.is_ok());
  ASSERT_EQ(sink.out.size(), 3U);
  EXPECT_EQ(sink.out[0].cdr.back(), 2);
  EXPECT_EQ(sink.out[2].cdr.back(), 6);
  EXPECT_EQ(sink.out[0].topic, "replay/a");
  EXPECT_EQ(sink.out[0].source_ns, timer.wall_now_ns());
  EXPECT_EQ(sink.out[2].at_ns, sink.out[0].at_ns) << "as fast as possible does not sleep";
}

TEST_F(PlayerTest, StartPausedStepsThenStops) {
  BagReader reader(dir_);
  FakeTimer timer;
  RecordingSink sink(timer);
  PlaybackControl control;
  PlayOptions options;
  options.start_paused = true;
  options.step_count = 3;
  options.loop = true;
  auto stats = play(reader, options, sink, timer, control);
  ASSERT_TRUE(stats.is_ok());
  ASSERT_EQ(sink.out.size(), 3U);
  EXPECT_EQ(sink.out[2].cdr.back(), 2);
  EXPECT_EQ(sink.out[1].at_ns - sink.out[0].at_ns, options.step_interval_ns);
}

TEST_F(PlayerTest, LoopsUntilStopped) {
  BagReader reader(dir_);
  FakeTimer timer;
  PlaybackControl control;
  struct StopAfter final : PlaybackSink {
    PlaybackControl* control;
    int n = 0;
    Status publish(const std::string&, const StoredMessage&, TimestampNs) override {
      if (++n == 25) control->stop = true;
      return Status::ok();
    }
  } sink;
  sink.control = &control;
  PlayOptions options;
  options.loop = true;
  options.as_fast_as_possible = true;
  auto stats = play(reader, options, sink, timer, control);
  ASSERT_TRUE(stats.is_ok());
  EXPECT_EQ(stats->published, 25U);
  EXPECT_EQ(stats->loops, 2U);
}

TEST_F(PlayerTest, EmptyWindowOrNoTopicIsAnError) {
  BagReader reader(dir_);
  FakeTimer timer;
  RecordingSink sink(timer);
  PlaybackControl control;
  PlayOptions options;
  options.window.begin_ns = kStart + 10 * kNsPerSecond;
  EXPECT_FALSE(play(reader, options, sink, timer, control).is_ok());
  PlayOptions none;
  none.filter.allow = {"nope"};
  EXPECT_FALSE(play(reader, none, sink, timer, control).is_ok());
  EXPECT_TRUE(sink.out.empty());
}

}  // namespace
}  // namespace cooptraj::bag
