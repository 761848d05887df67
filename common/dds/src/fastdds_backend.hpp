#pragma once
#include <memory>

#include "cooptraj/dds/dds.hpp"

namespace cooptraj::dds::detail {
/// Creates a Fast DDS participant; throws DdsError / ConfigError.
std::unique_ptr<Participant> create_fastdds_participant(const ParticipantConfig& config);
}  // namespace cooptraj::dds::detail
