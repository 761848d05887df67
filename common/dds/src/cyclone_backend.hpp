#pragma once
#include <memory>

#include "cooptraj/dds/dds.hpp"

namespace cooptraj::dds::detail {
/// Creates a Cyclone DDS participant; throws DdsError / ConfigError.
std::unique_ptr<Participant> create_cyclone_participant(const ParticipantConfig& config);
}  // namespace cooptraj::dds::detail
