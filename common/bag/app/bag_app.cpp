#include "bag_app.hpp"

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/messages.hpp"

namespace cooptraj::bag_app {

void add_dds_options(CLI::App& command, DdsOptions& options) {
  command.add_option("--vendor", options.vendor, "DDS vendor: fastdds | cyclonedds")->capture_default_str();
  command.add_option("--domain", options.domain_id, "DDS domain id (0..232)")->capture_default_str();
  command.add_option("--profile-file", options.profile_file,
                     "Fast DDS XML profiles or Cyclone DDS XML (e.g. a loopback profile); empty = vendor defaults");
  command.add_option("--fastdds-profile", options.fastdds_profile, "Fast DDS participant profile in --profile-file")
      ->capture_default_str();
  command.add_option("--qos", options.qos, "QoS profile: reliable | reliable_keep_all (lossless: writers block) | sensor_stream")->capture_default_str();
  command.add_flag("--ros2-naming", options.ros2_naming,
                   "ROS 2 names on the wire: topics rt/<topic>, types cooptraj_msgs::msg::dds_::<Type>_");
}

dds::ParticipantConfig participant_config(const DdsOptions& options, const std::string& participant_name) {
  dds::ParticipantConfig config;
  config.vendor = dds::parse_vendor(options.vendor);
  config.domain_id = options.domain_id;
  config.config_file = options.profile_file;
  config.fastdds_participant_profile = options.fastdds_profile;
  config.ros2_naming = options.ros2_naming;
  config.participant_name = participant_name;
  return config;
}

const std::vector<KnownTopic>& known_topics() {
  static const std::vector<KnownTopic> kTopics = {
      {topics::kDetections, dds::MessageType::kDetectionArray},
      {topics::kEgoState, dds::MessageType::kEgoState},
      {topics::kVehicleState, dds::MessageType::kVehicleState},
      {topics::kTracks, dds::MessageType::kTrackArray},
      {topics::kAgentStatus, dds::MessageType::kAgentStatus},
      {topics::kCameraImage, dds::MessageType::kCompressedImage},
  };
  return kTopics;
}

KnownTopic parse_topic(const std::string& entry) {
  const std::size_t eq = entry.find('=');
  if (eq == std::string::npos) {
    for (const KnownTopic& t : known_topics()) {
      if (t.name == entry) return t;
    }
    throw ConfigError("topic '" + entry + "' is not a CoopTraj topic; give its type as NAME=TYPE");
  }
  const std::string name = entry.substr(0, eq);
  const std::string type_name = entry.substr(eq + 1);
  const auto type = dds::message_type_from_name(type_name);
  if (name.empty() || !type) throw ConfigError("topic '" + entry + "': unknown message type '" + type_name + "'");
  return {name, *type};
}

}  // namespace cooptraj::bag_app
