// Vendor-neutral parts of the DDS adapter: names, the QoS table, GUID text.

#include <array>
#include <cstdio>
#include <system_error>

#include "cooptraj/common/error.hpp"
#include "cooptraj/dds/dds.hpp"

namespace cooptraj::dds {

namespace {

struct TypeNames {
  MessageType type;
  const char* dds;
  const char* ros;
};

constexpr std::array<TypeNames, 6> kTypeNames{{
    {MessageType::kDetectionArray, "cooptraj_msgs::msg::DetectionArray", "cooptraj_msgs/msg/DetectionArray"},
    {MessageType::kEgoState, "cooptraj_msgs::msg::EgoState", "cooptraj_msgs/msg/EgoState"},
    {MessageType::kVehicleState, "cooptraj_msgs::msg::VehicleState", "cooptraj_msgs/msg/VehicleState"},
    {MessageType::kTrackArray, "cooptraj_msgs::msg::TrackArray", "cooptraj_msgs/msg/TrackArray"},
    {MessageType::kAgentStatus, "cooptraj_msgs::msg::AgentStatus", "cooptraj_msgs/msg/AgentStatus"},
    {MessageType::kCompressedImage, "cooptraj_msgs::msg::CompressedImage", "cooptraj_msgs/msg/CompressedImage"},
}};

}  // namespace

const char* to_string(Vendor vendor) noexcept {
  return vendor == Vendor::kFastDds ? "fastdds" : "cyclonedds";
}

Vendor parse_vendor(std::string_view name) {
  if (name == "fastdds") return Vendor::kFastDds;
  if (name == "cyclonedds") return Vendor::kCycloneDds;
  throw ConfigError("unknown DDS vendor '" + std::string(name) + "' (expected fastdds or cyclonedds)");
}

const char* to_string(QosProfile profile) noexcept {
  switch (profile) {
    case QosProfile::kSensorStream: return "sensor_stream";
    case QosProfile::kReliable: return "reliable";
    case QosProfile::kReliableKeepAll: return "reliable_keep_all";
  }
  return "";
}

QosProfile parse_qos_profile(std::string_view name) {
  for (QosProfile p : {QosProfile::kSensorStream, QosProfile::kReliable, QosProfile::kReliableKeepAll}) {
    if (name == to_string(p)) return p;
  }
  throw ConfigError("unknown QoS profile '" + std::string(name) +
                    "' (expected sensor_stream, reliable or reliable_keep_all)");
}

QosSettings qos_settings(QosProfile profile) noexcept {
  QosSettings s;
  switch (profile) {
    case QosProfile::kSensorStream:
      s.reliable = false;
      s.history_depth = 10;
      break;
    case QosProfile::kReliable:
      s.reliable = true;
      s.history_depth = 100;
      break;
    case QosProfile::kReliableKeepAll:
      s.reliable = true;
      s.keep_all = true;
      // In flight at most 500 samples (8 MiB of 16 KiB ones: more overflows
      // socket buffers and reliable delivery crawls through repairs, see
      // bench_record_dds.cpp); quick heartbeats bring acks back quickly. A
      // writer that cannot get rid of a sample within a second has no reader
      // able to keep up.
      s.max_samples = 500;
      s.max_blocking_ns = kNsPerSecond;
      s.heartbeat_period_ns = 10 * kNsPerMs;
      break;
  }
  return s;
}

const char* dds_type_name(MessageType type) noexcept {
  for (const auto& t : kTypeNames) {
    if (t.type == type) return t.dds;
  }
  return "";
}

const char* ros_type_name(MessageType type) noexcept {
  for (const auto& t : kTypeNames) {
    if (t.type == type) return t.ros;
  }
  return "";
}

std::string ros2_dds_type_name(MessageType type) {
  const std::string ros = ros_type_name(type);  // "cooptraj_msgs/msg/DetectionArray"
  const std::size_t slash = ros.rfind('/');
  return "cooptraj_msgs::msg::dds_::" + ros.substr(slash + 1) + "_";
}

std::string wire_topic_name(std::string_view topic, bool ros2_naming) {
  if (!ros2_naming) return std::string(topic);
  if (!topic.empty() && topic.front() == '/') topic.remove_prefix(1);
  return "rt/" + std::string(topic);
}

std::optional<MessageType> message_type_from_name(std::string_view name) noexcept {
  for (const auto& t : kTypeNames) {
    if (name == t.dds || name == t.ros) return t.type;
  }
  return std::nullopt;
}

std::string guid_to_string(const std::uint8_t (&bytes)[16]) {
  std::string out(32, '0');
  static constexpr char kHex[] = "0123456789abcdef";
  for (int i = 0; i < 16; ++i) {
    out[static_cast<std::size_t>(2 * i)] = kHex[bytes[i] >> 4];
    out[static_cast<std::size_t>(2 * i + 1)] = kHex[bytes[i] & 0x0f];
  }
  return out;
}

std::vector<SecurityFile> security_files(const SecurityConfig& config) {
  return {{"identity_ca", &config.identity_ca}, {"identity_certificate", &config.identity_certificate},
          {"private_key", &config.private_key}, {"permissions_ca", &config.permissions_ca},
          {"governance", &config.governance},   {"permissions", &config.permissions}};
}

std::optional<SecurityFileProblem> security_file_problem(const SecurityConfig& config) {
  if (!config.enabled) return std::nullopt;
  for (const SecurityFile& file : security_files(config)) {
    if (file.path->empty()) return SecurityFileProblem{file.key, "must be set when security is enabled"};
    std::error_code error;
    if (!std::filesystem::is_regular_file(*file.path, error)) {
      return SecurityFileProblem{file.key, "file '" + file.path->string() + "' does not exist"};
    }
  }
  return std::nullopt;
}

std::string security_files_text(const SecurityConfig& config) {
  std::string out;
  for (const SecurityFile& file : security_files(config)) {
    if (!out.empty()) out += ", ";
    out += std::string(file.key) + " '" + file.path->string() + "'";
  }
  return out;
}

}  // namespace cooptraj::dds
