#pragma once
/// @file bag_app.hpp
/// Shared pieces of the cooptraj-bag subcommands: DDS options on the command
/// line and the known CoopTraj topics.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cooptraj/dds/dds.hpp"

namespace cooptraj::bag_app {

/// The DDS options of record and play (the programs' `dds` section on the command line).
struct DdsOptions {
  std::string vendor = "fastdds";                      ///< fastdds | cyclonedds
  int domain_id = 0;                                   ///< 0..232
  std::string profile_file;                            ///< Fast DDS XML profiles / Cyclone XML; empty = defaults
  std::string fastdds_profile = "cooptraj_participant";  ///< participant profile in profile_file (Fast DDS)
  std::string qos = "reliable";                        ///< reliable | sensor_stream
  bool ros2_naming = false;                            ///< ROS 2 topic and type names on the wire
};

/// Adds --vendor, --domain, --profile-file, --fastdds-profile, --qos, --ros2-naming to `command`.
void add_dds_options(CLI::App& command, DdsOptions& options);

/// The participant `options` describe; throws ConfigError / DdsError.
dds::ParticipantConfig participant_config(const DdsOptions& options, const std::string& participant_name);

/// A topic with its message type.
struct KnownTopic {
  std::string name;
  dds::MessageType type;
};

/// Every CoopTraj topic (messages.hpp `topics::k...`) with its type. DDS
/// offers no portable topic discovery through common/dds, so "every topic"
/// means this list.
[[nodiscard]] const std::vector<KnownTopic>& known_topics();

/// Parses "NAME" (a known topic) or "NAME=TYPE" (TYPE in DDS or ROS style);
/// throws ConfigError naming the entry.
[[nodiscard]] KnownTopic parse_topic(const std::string& entry);

using Action = std::function<int()>;
Action add_record_command(CLI::App& parent);
Action add_info_command(CLI::App& parent);
Action add_play_command(CLI::App& parent);

}  // namespace cooptraj::bag_app
