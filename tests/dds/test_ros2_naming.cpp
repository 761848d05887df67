// ROS 2 naming on the wire (ParticipantConfig::ros2_naming): topics "rt/...",
// types "cooptraj_msgs::msg::dds_::X_", on both vendors and between them; a
// participant with ROS 2 naming and one without do not match (the names on the
// wire really differ).

#include <gtest/gtest.h>

#include <chrono>

#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"
#include "sample_messages.hpp"

namespace cooptraj {
namespace {

using dds::Vendor;

TEST(Ros2Naming, NamesAreRos2s) {
  EXPECT_EQ(dds::ros2_dds_type_name(dds::MessageType::kDetectionArray), "cooptraj_msgs::msg::dds_::DetectionArray_");
  EXPECT_EQ(dds::ros2_dds_type_name(dds::MessageType::kCompressedImage), "cooptraj_msgs::msg::dds_::CompressedImage_");
  EXPECT_EQ(dds::wire_topic_name("cooptraj/tracks", true), "rt/cooptraj/tracks");
  EXPECT_EQ(dds::wire_topic_name("/cooptraj/tracks", true), "rt/cooptraj/tracks");
  EXPECT_EQ(dds::wire_topic_name("cooptraj/tracks", false), "cooptraj/tracks");
}

std::unique_ptr<dds::Participant> participant(Vendor vendor, int domain, bool ros2) {
  dds::ParticipantConfig config = testing::loopback_config(vendor, domain);
  config.ros2_naming = ros2;
  return dds::Participant::create(config);
}

struct Case {
  Vendor writer, reader;
  int offset;
};

class Ros2NamingInterop : public ::testing::TestWithParam<Case> {};

TEST_P(Ros2NamingInterop, DetectionsArriveFieldEqualBetweenRos2NamedParticipants) {
  const Case c = GetParam();
  const int domain = testing::test_domain_id(150 + c.offset);
  auto reader_participant = participant(c.reader, domain, true);
  auto writer_participant = participant(c.writer, domain, true);
  dds::Subscriber<DetectionArray> subscriber(*reader_participant, "cooptraj/detections", dds::QosProfile::kReliable);
  dds::Publisher<DetectionArray> publisher(*writer_participant, "cooptraj/detections", dds::QosProfile::kReliable);
  ASSERT_TRUE(testing::wait_until([&] { return publisher.matched_readers() > 0 && subscriber.matched_writers() > 0; }));
  const DetectionArray sent = testing::sample_detection_array(3);
  ASSERT_TRUE(publisher.publish(sent, sent.header.sensor_stamp_ns).is_ok());
  std::vector<dds::Received<DetectionArray>> got;
  ASSERT_TRUE(testing::wait_until([&] {
    for (auto& r : subscriber.take_all()) got.push_back(std::move(r));
    return !got.empty();
  }));
  EXPECT_EQ(got.front().message, sent);
}

TEST_P(Ros2NamingInterop, Ros2NamedAndPlainParticipantsDoNotMatch) {
  const Case c = GetParam();
  const int domain = testing::test_domain_id(154 + c.offset);
  auto reader_participant = participant(c.reader, domain, false);
  auto writer_participant = participant(c.writer, domain, true);
  dds::Subscriber<TrackArray> subscriber(*reader_participant, "cooptraj/tracks", dds::QosProfile::kReliable);
  dds::Publisher<TrackArray> publisher(*writer_participant, "cooptraj/tracks", dds::QosProfile::kReliable);
  // A control on the same domain with the same naming as the reader matches it, so discovery itself works.
  auto control_participant = participant(c.writer, domain, false);
  dds::Publisher<TrackArray> control(*control_participant, "cooptraj/tracks", dds::QosProfile::kReliable);
  ASSERT_TRUE(testing::wait_until([&] { return control.matched_readers() > 0; }));
  EXPECT_FALSE(testing::wait_until([&] { return publisher.matched_readers() > 0; }, std::chrono::milliseconds(1500)));
  EXPECT_EQ(subscriber.matched_writers(), 1u);
}

INSTANTIATE_TEST_SUITE_P(BothVendors, Ros2NamingInterop,
                         ::testing::Values(Case{Vendor::kFastDds, Vendor::kCycloneDds, 0},
                                           Case{Vendor::kCycloneDds, Vendor::kFastDds, 1},
                                           Case{Vendor::kFastDds, Vendor::kFastDds, 2},
                                           Case{Vendor::kCycloneDds, Vendor::kCycloneDds, 3}),
                         [](const auto& p) {
                           return std::string(dds::to_string(p.param.writer)) + "_to_" +
                                  dds::to_string(p.param.reader);
                         });

}  // namespace
}  // namespace cooptraj
