// Real cooptraj-bag processes over loopback DDS: a scripted Fast DDS publisher
// -> `cooptraj-bag record` -> SIGINT -> bag compared byte for byte with what
// was sent -> `cooptraj-bag play` on Cyclone DDS -> every sample field-equal at
// a Cyclone reader. A recorder killed with SIGKILL leaves a readable bag.
// `info` output; `play --start-paused --step-count`; unknown types skipped.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include "bag_test_support.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "process.hpp"
#include "sample_messages.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;
using dds::Vendor;
using testing::loopback_participant;
using testing::Process;
using testing::TempDir;
using testing::test_domain_id;
using testing::wait_until;

const std::string kBag = std::string(COOPTRAJ_BINARY_DIR) + "/bin/cooptraj-bag";
const std::string kProfiles = std::string(COOPTRAJ_SOURCE_DIR) + "/tests/dds/profiles/";

std::vector<std::string> dds_args(Vendor vendor, int domain) {
  std::vector<std::string> args{"--vendor", dds::to_string(vendor), "--domain", std::to_string(domain)};
  if (vendor == Vendor::kFastDds) {
    args.insert(args.end(), {"--profile-file", kProfiles + "fastdds_loopback.xml", "--fastdds-profile",
                             "cooptraj_test_loopback"});
  } else {
    args.insert(args.end(), {"--profile-file", kProfiles + "cyclonedds_loopback.xml"});
  }
  return args;
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// All messages of a bag, in order.
std::vector<bag::StoredMessage> read_all(const bag::BagReader& reader) {
  std::vector<bag::StoredMessage> out;
  auto cursor = reader.messages();
  bag::StoredMessage m;
  for (int guard = 0; guard < 100000; ++guard) {
    Result<bool> got = cursor.next(m);
    if (!got) continue;
    if (!got.value()) break;
    out.push_back(m);
  }
  return out;
}

TEST(BagRecordPlay, FastDdsRecordingReplaysToCycloneFieldEqual) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "session";
  const int domain = test_domain_id(60);
  auto source = loopback_participant(Vendor::kFastDds, domain);
  dds::Publisher<TrackArray> tracks(*source, topics::kTracks, dds::QosProfile::kReliable);
  // A tap beside the recorder keeps the bytes as they were on the wire.
  dds::RawSubscriber tap_tracks(*source, dds::MessageType::kTrackArray, topics::kTracks, dds::QosProfile::kReliable);
  dds::RawSubscriber tap_ego(*source, dds::MessageType::kEgoState, topics::kEgoState, dds::QosProfile::kReliable);

  Process recorder(kBag, concat({"record", "-o", dir.string()}, dds_args(Vendor::kFastDds, domain)),
                   (tmp.path() / "record.log").string());
  ASSERT_TRUE(wait_until([&] { return tracks.matched_readers() >= 2; })) << recorder.output();
  // An agent that appears after the recorder started is recorded too.
  auto late_agent = loopback_participant(Vendor::kFastDds, domain);
  dds::Publisher<EgoState> ego(*late_agent, topics::kEgoState, dds::QosProfile::kReliable);
  ASSERT_TRUE(wait_until([&] { return ego.matched_readers() >= 2; })) << recorder.output();

  constexpr int kCount = 20;
  std::vector<TrackArray> sent_tracks;
  std::vector<EgoState> sent_ego;
  for (int i = 0; i < kCount; ++i) {
    sent_tracks.push_back(testing::sample<TrackArray>(static_cast<std::uint32_t>(i)));
    sent_ego.push_back(testing::sample<EgoState>(static_cast<std::uint32_t>(100 + i)));
    ASSERT_TRUE(tracks.publish(sent_tracks.back(), 1'700'000'000'000'000'000 + i * 1000).is_ok());
    ASSERT_TRUE(ego.publish(sent_ego.back(), 1'700'000'000'500'000'000 + i * 1000).is_ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::vector<dds::RawSample> tapped_tracks;
  std::vector<dds::RawSample> tapped_ego;
  ASSERT_TRUE(wait_until([&] {
    for (auto& s : tap_tracks.take_all()) tapped_tracks.push_back(std::move(s));
    for (auto& s : tap_ego.take_all()) tapped_ego.push_back(std::move(s));
    return tapped_tracks.size() == kCount && tapped_ego.size() == kCount;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(700));  // the recorder commits every 200 ms
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait(std::chrono::seconds(15)), 0) << recorder.output();

  // The bag holds the wire bytes, in order, with the writers' source stamps.
  const bag::BagReader reader(dir);
  EXPECT_TRUE(reader.problems().empty()) << reader.problems().front();
  const auto stored = read_all(reader);
  ASSERT_EQ(stored.size(), 2U * kCount);
  std::size_t t = 0;
  std::size_t e = 0;
  TimestampNs previous = 0;
  for (const bag::StoredMessage& m : stored) {
    EXPECT_GE(m.receive_stamp_ns, previous);
    previous = m.receive_stamp_ns;
    EXPECT_EQ(m.writer_id.size(), 32U);
    if (m.topic == bag::ros_topic_name(topics::kTracks)) {
      ASSERT_LT(t, tapped_tracks.size());
      EXPECT_EQ(m.cdr, tapped_tracks[t].cdr) << "track sample " << t;
      EXPECT_EQ(m.source_stamp_ns, tapped_tracks[t].info.source_stamp_ns);
      ++t;
    } else {
      ASSERT_EQ(m.topic, "/cooptraj/ego_state");  // stored under its ROS name
      ASSERT_LT(e, tapped_ego.size());
      EXPECT_EQ(m.cdr, tapped_ego[e].cdr) << "ego sample " << e;
      EXPECT_EQ(m.source_stamp_ns, tapped_ego[e].info.source_stamp_ns);
      ++e;
    }
  }
  const auto& types = reader.topic_stats();
  const auto track_stats = std::find_if(types.begin(), types.end(),
                                        [](const bag::TopicStats& s) { return s.topic.name == bag::ros_topic_name(topics::kTracks); });
  ASSERT_NE(track_stats, types.end());
  EXPECT_EQ(track_stats->topic.type, "cooptraj_msgs/msg/TrackArray");
  EXPECT_EQ(track_stats->message_count, static_cast<std::uint64_t>(kCount));

  // Replay on Cyclone DDS, tracks remapped, to Cyclone readers.
  auto consumer = loopback_participant(Vendor::kCycloneDds, domain);
  dds::Subscriber<TrackArray> replayed_tracks(*consumer, "replay/tracks", dds::QosProfile::kReliable);
  dds::Subscriber<EgoState> replayed_ego(*consumer, topics::kEgoState, dds::QosProfile::kReliable);
  Process player(kBag,
                 concat({"play", dir.string(), "--rate", "4", "--remap", "cooptraj/tracks:=replay/tracks",
                         "--wait-for-subscribers", "20"},
                        dds_args(Vendor::kCycloneDds, domain)),
                 (tmp.path() / "play.log").string());
  ASSERT_EQ(player.wait(std::chrono::seconds(40)), 0) << player.output();
  EXPECT_NE(player.output().find("published 40 messages"), std::string::npos) << player.output();
  std::vector<dds::Received<TrackArray>> got_tracks;
  std::vector<dds::Received<EgoState>> got_ego;
  ASSERT_TRUE(wait_until([&] {
    for (auto& s : replayed_tracks.take_all()) got_tracks.push_back(std::move(s));
    for (auto& s : replayed_ego.take_all()) {
      if (s.info.source_stamp_ns >= 1'700'000'000'500'000'000) got_ego.push_back(std::move(s));
    }
    return got_tracks.size() >= kCount && got_ego.size() >= kCount;
  }, std::chrono::milliseconds(10000))) << got_tracks.size() << " tracks, " << got_ego.size() << " ego states";
  ASSERT_EQ(got_tracks.size(), static_cast<std::size_t>(kCount));
  ASSERT_EQ(got_ego.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    EXPECT_TRUE(got_tracks[i].message == sent_tracks[i]) << "track " << i;
    EXPECT_EQ(got_tracks[i].info.source_stamp_ns, 1'700'000'000'000'000'000 + i * 1000);
    EXPECT_TRUE(got_ego[i].message == sent_ego[i]) << "ego " << i;
  }
}

TEST(BagRecordPlay, RecorderKilledWithSigkillLeavesReadableBag) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "killed";
  const int domain = test_domain_id(61);
  auto source = loopback_participant(Vendor::kFastDds, domain);
  dds::Publisher<TrackArray> tracks(*source, topics::kTracks, dds::QosProfile::kReliable);
  Process recorder(kBag,
                   concat({"record", "-o", dir.string(), "--topics", topics::kTracks, "--commit-interval-ms", "200"},
                          dds_args(Vendor::kFastDds, domain)),
                   (tmp.path() / "record.log").string());
  ASSERT_TRUE(wait_until([&] { return tracks.matched_readers() >= 1; })) << recorder.output();
  // 100 Hz for 1.5 s, then the recorder dies mid-stream.
  int published = 0;
  for (; published < 150; ++published) {
    ASSERT_TRUE(tracks.publish(testing::sample<TrackArray>(static_cast<std::uint32_t>(published))).is_ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  recorder.signal(SIGKILL);
  ASSERT_EQ(recorder.wait(std::chrono::seconds(5)), 128 + SIGKILL);

  const bag::BagReader reader(dir);
  const auto stored = read_all(reader);
  EXPECT_EQ(stored.size(), reader.metadata().message_count);
  // At most the last second is lost (commit every 200 ms; the slack is CPU starvation).
  EXPECT_GE(stored.size(), static_cast<std::size_t>(published - 100)) << recorder.output();
  EXPECT_LE(stored.size(), static_cast<std::size_t>(published));
  for (const auto& m : stored) {
    ASSERT_GE(m.cdr.size(), 4U);
    EXPECT_EQ(m.cdr[0], 0x00);
  }
  // The stale metadata.yaml (rewritten once a second) is reported, not trusted.
  const auto claimed = reader.metadata_file();
  ASSERT_TRUE(claimed.has_value());
  if (claimed->message_count != stored.size()) {
    ASSERT_FALSE(reader.problems().empty());
    EXPECT_NE(reader.problems().front().find("stale"), std::string::npos) << reader.problems().front();
  }
  Process info(kBag, {"info", dir.string()}, (tmp.path() / "info.log").string());
  ASSERT_EQ(info.wait(std::chrono::seconds(10)), 0) << info.output();
  EXPECT_NE(info.output().find("Messages:          " + std::to_string(stored.size())), std::string::npos)
      << info.output();
}

// reliable_keep_all: a writer bursting as fast as write() returns, far faster
// than the recorder stores, loses nothing: the recorder's full queue holds
// back the middleware, the writer's full history blocks write(). (With keep
// last 100 the same burst reaches the bag as a few per cent.)
void expect_lossless_burst(Vendor vendor, int domain) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "burst";
  auto source = loopback_participant(vendor, domain);
  dds::Publisher<TrackArray> tracks(*source, topics::kTracks, dds::QosProfile::kReliableKeepAll);
  // A small recorder queue, so the back-pressure path is taken for sure.
  Process recorder(kBag,
                   concat({"record", "-o", dir.string(), "--topics", topics::kTracks, "--qos", "reliable_keep_all",
                           "--queue", "50"},
                          dds_args(vendor, domain)),
                   (tmp.path() / "record.log").string());
  ASSERT_TRUE(wait_until([&] { return tracks.matched_readers() >= 1; })) << recorder.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  constexpr int kCount = 20000;
  TrackArray sample = testing::sample<TrackArray>(0);
  for (int i = 0; i < kCount; ++i) {
    sample.header.sequence_number = static_cast<std::uint32_t>(i);
    const Status s = tracks.publish(sample);
    ASSERT_TRUE(s.is_ok()) << "sample " << i << ": " << s.message();
  }
  ASSERT_TRUE(wait_until(
      [&] {
        try {
          return bag::BagReader(dir).metadata().message_count >= kCount;
        } catch (const Error&) {
          return false;
        }
      },
      std::chrono::seconds(60)))
      << recorder.output();
  recorder.signal(SIGINT);
  ASSERT_EQ(recorder.wait(std::chrono::seconds(15)), 0) << recorder.output();
  EXPECT_EQ(recorder.output().find("dropped"), std::string::npos) << recorder.output();

  const auto stored = read_all(bag::BagReader(dir));
  ASSERT_EQ(stored.size(), static_cast<std::size_t>(kCount));
  for (int i = 0; i < kCount; ++i) {
    Result<TrackArray> got = dds::decode_cdr<TrackArray>(stored[static_cast<std::size_t>(i)].cdr);
    ASSERT_TRUE(got.is_ok()) << i;
    ASSERT_EQ(got.value().header.sequence_number, static_cast<std::uint32_t>(i)) << "in writer order";
  }
}

TEST(BagRecordPlay, KeepAllBurstIsRecordedWithoutLossFastDds) {
  expect_lossless_burst(Vendor::kFastDds, test_domain_id(64));
}

TEST(BagRecordPlay, KeepAllBurstIsRecordedWithoutLossCycloneDds) {
  expect_lossless_burst(Vendor::kCycloneDds, test_domain_id(65));
}

// A full disk (here a 3 MB file size limit on the recorder process) stops the
// recording with one clear error; what was committed stays readable.
TEST(BagRecordPlay, RecorderStopsWithOneErrorWhenTheDiskIsFull) {
  if (!fs::exists("/usr/bin/prlimit")) GTEST_SKIP() << "/usr/bin/prlimit (util-linux) is needed to limit file sizes";
  TempDir tmp;
  const fs::path dir = tmp.path() / "full";
  const int domain = test_domain_id(63);
  auto source = loopback_participant(Vendor::kFastDds, domain);
  dds::Publisher<CompressedImage> images(*source, topics::kCameraImage, dds::QosProfile::kReliable);
  Process recorder("/usr/bin/prlimit",
                   concat({"--fsize=3000000", kBag, "record", "-o", dir.string(), "--topics", topics::kCameraImage},
                          dds_args(Vendor::kFastDds, domain)),
                   (tmp.path() / "record.log").string());
  ASSERT_TRUE(wait_until([&] { return images.matched_readers() >= 1; })) << recorder.output();
  int rc = -1;
  for (std::uint32_t i = 0; i < 2000 && rc < 0; ++i) {
    (void)images.publish(testing::sample_compressed_image(i, 16 * 1024));
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
    if (i % 20 == 0) rc = recorder.wait(std::chrono::milliseconds(1));
  }
  if (rc < 0) rc = recorder.wait(std::chrono::seconds(10));
  EXPECT_EQ(rc, 1) << recorder.output();
  const std::string out = recorder.output();
  const std::size_t first = out.find("disk full writing");
  ASSERT_NE(first, std::string::npos) << out;
  EXPECT_EQ(out.find("disk full writing", first + 1), std::string::npos) << "one error, not a flood:\n" << out;
  EXPECT_NE(out.find("full_0.db3"), std::string::npos) << out;

  const bag::BagReader reader(dir);
  const auto stored = read_all(reader);
  EXPECT_GT(stored.size(), 20U);
  EXPECT_EQ(stored.size(), reader.metadata().message_count);
  for (const auto& m : stored) EXPECT_GT(m.cdr.size(), 16U * 1024U);
}

/// A bag of `n` TrackArray samples (valid CDR captured from DDS) 100 ms apart,
/// plus one message of a type cooptraj-bag does not know.
void write_track_bag(const fs::path& dir, int n, int domain) {
  auto participant = loopback_participant(Vendor::kFastDds, domain);
  dds::Publisher<TrackArray> pub(*participant, "cooptraj/test/capture", dds::QosProfile::kReliable);
  dds::RawSubscriber raw(*participant, dds::MessageType::kTrackArray, "cooptraj/test/capture",
                         dds::QosProfile::kReliable);
  ASSERT_TRUE(wait_until([&] { return pub.matched_readers() > 0; }));
  bag::BagWriter writer(dir);
  const std::size_t t = writer.add_topic({topics::kTracks, "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
  const std::size_t u = writer.add_topic({"other/topic", "other_msgs/msg/Thing", "cdr", ""}).value();
  constexpr TimestampNs kStart = 1'700'000'000'000'000'000;
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(pub.publish(testing::sample<TrackArray>(static_cast<std::uint32_t>(i))).is_ok());
    std::optional<dds::RawSample> s;
    ASSERT_TRUE(wait_until([&] { return (s = raw.take()).has_value(); }));
    ASSERT_TRUE(writer.write(t, kStart + i * 100 * kNsPerMs, kStart + i, s->info.writer_id, s->cdr).is_ok());
  }
  ASSERT_TRUE(writer.write(u, kStart + 50 * kNsPerMs, 0, "", std::vector<std::uint8_t>{0, 1, 0, 0, 9}).is_ok());
  ASSERT_TRUE(writer.close().is_ok());
}

TEST(BagRecordPlay, StartPausedStepCountPlaysExactlyThatManyAndSkipsUnknownTypes) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "steps";
  const int domain = test_domain_id(62);
  write_track_bag(dir, 8, domain);
  auto consumer = loopback_participant(Vendor::kFastDds, domain);
  dds::Subscriber<TrackArray> sub(*consumer, topics::kTracks, dds::QosProfile::kReliable);
  Process player(kBag,
                 concat({"play", dir.string(), "--start-paused", "--step-count", "3", "--wait-for-subscribers", "20"},
                        dds_args(Vendor::kFastDds, domain)),
                 (tmp.path() / "play.log").string());
  const int rc = player.wait(std::chrono::seconds(30));
  EXPECT_EQ(rc, 0) << player.output();
  EXPECT_NE(player.output().find("other/topic has unknown type 'other_msgs/msg/Thing'"), std::string::npos)
      << player.output();
  std::vector<dds::Received<TrackArray>> got;
  wait_until([&] {
    for (auto& s : sub.take_all()) got.push_back(std::move(s));
    return got.size() >= 3;
  }, std::chrono::milliseconds(5000));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (auto& s : sub.take_all()) got.push_back(std::move(s));
  ASSERT_EQ(got.size(), 3U) << player.output();
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_TRUE(got[i].message == testing::sample<TrackArray>(i)) << i;
}

TEST(BagRecordPlay, InfoPrintsTopicsTypesCountsDurationAndRate) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "info";
  {
    bag::BagWriter writer(dir);
    const std::size_t t = writer.add_topic({topics::kTracks, "cooptraj_msgs/msg/TrackArray", "cdr", ""}).value();
    const std::size_t e = writer.add_topic({topics::kEgoState, "cooptraj_msgs/msg/EgoState", "cdr", ""}).value();
    constexpr TimestampNs kStart = 1'700'000'000'000'000'000;
    for (int i = 0; i <= 10; ++i) {
      ASSERT_TRUE(writer.write(t, kStart + i * 100 * kNsPerMs, 0, "", std::vector<std::uint8_t>(40, 1)).is_ok());
    }
    for (int i = 0; i <= 20; ++i) {
      ASSERT_TRUE(writer.write(e, kStart + i * 50 * kNsPerMs + 1, 0, "", std::vector<std::uint8_t>(40, 2)).is_ok());
    }
    ASSERT_TRUE(writer.close().is_ok());
  }
  Process info(kBag, {"info", dir.string()}, (tmp.path() / "info.log").string());
  ASSERT_EQ(info.wait(std::chrono::seconds(10)), 0) << info.output();
  const std::string out = info.output();
  for (const char* expected :
       {"Files:             info_0.db3", "Duration:          1.000 s", "Messages:          32",
        "Start:             2023-11-14 22:13:20.000000000 UTC", "cooptraj/tracks", "cooptraj_msgs/msg/TrackArray",
        "count 11", "rate    10.00 Hz", "cooptraj/ego_state", "count 21", "rate    20.00 Hz"}) {
    EXPECT_NE(out.find(expected), std::string::npos) << expected << "\n" << out;
  }
  Process missing(kBag, {"info", (tmp.path() / "nope").string()}, (tmp.path() / "missing.log").string());
  EXPECT_EQ(missing.wait(std::chrono::seconds(10)), 1);
  EXPECT_NE(missing.output().find((tmp.path() / "nope").string()), std::string::npos) << missing.output();
}

}  // namespace
}  // namespace cooptraj
