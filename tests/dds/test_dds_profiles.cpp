// The shipped DDS configuration files: Fast DDS endpoint profiles must say
// what CoopTraj's QoS table says (so the vendors cannot drift apart), the
// participant profiles must load, and the loopback deployment files must give
// working participants.

#include <gtest/gtest.h>

#include "cooptraj/config/message_binds.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "cooptraj/common/error.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_test_support.hpp"

namespace cooptraj {
namespace {

namespace fdds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

const std::string kDeployProfiles = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/dds/fastdds_profiles.xml";

class FastDdsProfiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ASSERT_EQ(fdds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(kDeployProfiles),
              ReturnCode::RETCODE_OK);
  }
};

void expect_matches_table(dds::QosProfile profile) {
  const dds::QosSettings table = dds::qos_settings(profile);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  const std::string base = std::string("cooptraj_") + dds::to_string(profile);

  fdds::DomainParticipant* participant = factory->create_participant_with_profile(
      testing::test_domain_id(90), "cooptraj_participant_loopback");
  ASSERT_NE(participant, nullptr);
  fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::Subscriber* subscriber = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);

  fdds::DataWriterQos wq;
  ASSERT_EQ(publisher->get_datawriter_qos_from_profile(base + "_writer", wq), ReturnCode::RETCODE_OK) << base;
  EXPECT_EQ(wq.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS, table.reliable) << base;
  EXPECT_EQ(wq.durability().kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS, table.transient_local) << base;
  if (table.keep_all) {
    EXPECT_EQ(wq.history().kind, fdds::KEEP_ALL_HISTORY_QOS) << base;
    EXPECT_EQ(wq.resource_limits().max_samples, table.max_samples) << base;
    EXPECT_EQ(wq.resource_limits().max_samples_per_instance, table.max_samples) << base;
  } else {
    EXPECT_EQ(wq.history().kind, fdds::KEEP_LAST_HISTORY_QOS) << base;
    EXPECT_EQ(wq.history().depth, table.history_depth) << base;
  }
  EXPECT_EQ(wq.reliability().max_blocking_time.to_ns(), table.max_blocking_ns) << base;
  EXPECT_EQ(wq.liveliness().kind, fdds::AUTOMATIC_LIVELINESS_QOS) << base;
  EXPECT_DOUBLE_EQ(wq.liveliness().lease_duration.to_ns() * 1.0, static_cast<double>(table.liveliness_lease_ns));
  EXPECT_EQ(wq.reliable_writer_qos().times.heartbeatPeriod.to_ns(), table.heartbeat_period_ns) << base;
  // Every writer sends synchronously, as the built-in table does (an asynchronous
  // writer's large samples were lost to Cyclone DDS readers; see fastdds_backend.cpp).
  EXPECT_EQ(wq.publish_mode().kind, fdds::SYNCHRONOUS_PUBLISH_MODE) << base;

  fdds::DataReaderQos rq;
  ASSERT_EQ(subscriber->get_datareader_qos_from_profile(base + "_reader", rq), ReturnCode::RETCODE_OK) << base;
  EXPECT_EQ(rq.reliability().kind == fdds::RELIABLE_RELIABILITY_QOS, table.reliable) << base;
  if (table.keep_all) {
    EXPECT_EQ(rq.history().kind, fdds::KEEP_ALL_HISTORY_QOS) << base;
    EXPECT_EQ(rq.resource_limits().max_samples, table.max_samples) << base;
  } else {
    EXPECT_EQ(rq.history().depth, table.history_depth) << base;
  }
  EXPECT_DOUBLE_EQ(rq.liveliness().lease_duration.to_ns() * 1.0, static_cast<double>(table.liveliness_lease_ns));

  participant->delete_contained_entities();
  factory->delete_participant(participant);
}

TEST_F(FastDdsProfiles, SensorStreamProfileMatchesQosTable) { expect_matches_table(dds::QosProfile::kSensorStream); }
TEST_F(FastDdsProfiles, ReliableProfileMatchesQosTable) { expect_matches_table(dds::QosProfile::kReliable); }
TEST_F(FastDdsProfiles, ReliableKeepAllProfileMatchesQosTable) {
  expect_matches_table(dds::QosProfile::kReliableKeepAll);
}

TEST_F(FastDdsProfiles, EveryParticipantProfileExists) {
  fdds::DomainParticipantQos qos;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  EXPECT_EQ(factory->get_participant_qos_from_profile("cooptraj_participant", qos), ReturnCode::RETCODE_OK);
  EXPECT_EQ(factory->get_participant_qos_from_profile("cooptraj_participant_udp", qos), ReturnCode::RETCODE_OK);
  EXPECT_EQ(factory->get_participant_qos_from_profile("cooptraj_participant_loopback", qos), ReturnCode::RETCODE_OK);
}

TEST(DdsConfigFiles, LoopbackDeploymentFilesInteroperate) {
  const int domain = testing::test_domain_id(91);
  dds::ParticipantConfig fast;
  fast.vendor = dds::Vendor::kFastDds;
  fast.domain_id = domain;
  fast.config_file = kDeployProfiles;
  fast.fastdds_participant_profile = "cooptraj_participant_loopback";
  dds::ParticipantConfig cyclone;
  cyclone.vendor = dds::Vendor::kCycloneDds;
  cyclone.domain_id = domain;
  cyclone.config_file = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/dds/cyclonedds_loopback.xml";
  auto writer_side = dds::Participant::create(fast);
  auto reader_side = dds::Participant::create(cyclone);
  dds::Subscriber<AgentStatus> sub(*reader_side, "cooptraj/test/deploy_files", dds::QosProfile::kReliable);
  dds::Publisher<AgentStatus> pub(*writer_side, "cooptraj/test/deploy_files", dds::QosProfile::kReliable);
  ASSERT_TRUE(testing::wait_until([&] { return pub.matched_readers() > 0 && sub.matched_writers() > 0; }));
}

TEST(DdsConfigFiles, MissingOrBadFilesAreConfigErrorsNamingTheFile) {
  dds::ParticipantConfig config;
  config.domain_id = testing::test_domain_id(92);
  config.config_file = "/nonexistent/profiles.xml";
  for (const auto vendor : {dds::Vendor::kFastDds, dds::Vendor::kCycloneDds}) {
    config.vendor = vendor;
    try {
      (void)dds::Participant::create(config);
      ADD_FAILURE() << "no error for a missing file";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("/nonexistent/profiles.xml"), std::string::npos) << e.what();
    }
  }
  config.vendor = dds::Vendor::kFastDds;
  config.config_file = kDeployProfiles;
  config.fastdds_participant_profile = "no_such_profile";
  EXPECT_THROW((void)dds::Participant::create(config), ConfigError);
  config.domain_id = 233;
  EXPECT_THROW((void)dds::Participant::create(config), ConfigError);
}

TEST(DdsNames, TypeNamesRoundTrip) {
  for (const auto t : {dds::MessageType::kDetectionArray, dds::MessageType::kEgoState, dds::MessageType::kVehicleState,
                       dds::MessageType::kTrackArray, dds::MessageType::kAgentStatus,
                       dds::MessageType::kCompressedImage}) {
    EXPECT_EQ(dds::message_type_from_name(dds::dds_type_name(t)), t);
    EXPECT_EQ(dds::message_type_from_name(dds::ros_type_name(t)), t);
  }
  EXPECT_EQ(dds::message_type_from_name("std_msgs/msg/String"), std::nullopt);
  EXPECT_STREQ(dds::ros_type_name(dds::MessageType::kDetectionArray), "cooptraj_msgs/msg/DetectionArray");
  EXPECT_THROW((void)dds::parse_vendor("opendds"), ConfigError);
  EXPECT_THROW((void)dds::parse_qos_profile("best"), ConfigError);
}

TEST(DdsNames, TheConfigsQosNamesAreTheProfiles) {
  // config/message_binds.hpp spells the profiles for the YAML bindings, which do not link DDS.
  std::vector<std::string> from_configs(kQosProfileNames.begin(), kQosProfileNames.end());
  std::vector<std::string> from_dds;
  for (const auto p : {dds::QosProfile::kSensorStream, dds::QosProfile::kReliable, dds::QosProfile::kReliableKeepAll}) {
    from_dds.emplace_back(dds::to_string(p));
  }
  EXPECT_EQ(from_configs, from_dds);
  for (const std::string_view name : kQosProfileNames) EXPECT_NO_THROW((void)dds::parse_qos_profile(name));
}

}  // namespace
}  // namespace cooptraj
