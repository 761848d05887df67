#pragma once
/// @file message_binds.hpp
/// YAML bindings of the common domain types that configuration files use.

#include <array>
#include <string_view>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/stamp_source.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj {

/// A pose as `{x, y, z, roll, pitch, yaw}` [m, rad]; every key optional (0).
void bind(config::Node& node, Pose3D& pose);

/// The spellings of a StampSource (the agent's can.stamp and camera.stamp_source, decode-can's --stamp).
inline constexpr std::array<config::EnumName<StampSource>, 3> kStampSourceNames{{
    {"receive", StampSource::kReceive},
    {"sensor", StampSource::kSensor},
    {"sensor_else_receive", StampSource::kSensorElseReceive},
}};

/// The DDS QoS profile names an endpoint's `qos:` key may give (dds.hpp's QosProfile, whose parse_qos_profile
/// reads them; the configs are bound where DDS is not linked, so the names stand here once for both daemons).
inline constexpr std::array<std::string_view, 3> kQosProfileNames{"sensor_stream", "reliable", "reliable_keep_all"};

}  // namespace cooptraj
