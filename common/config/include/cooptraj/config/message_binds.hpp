#pragma once
/// @file message_binds.hpp
/// YAML bindings of the common domain types that configuration files use.

#include "cooptraj/common/messages.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj {

/// A pose as `{x, y, z, roll, pitch, yaw}` [m, rad]; every key optional (0).
void bind(config::Node& node, Pose3D& pose);

}  // namespace cooptraj
