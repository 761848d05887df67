// Participant factory: picks the backend.

#include "cooptraj/common/error.hpp"
#include "cooptraj/dds/dds.hpp"
#include "cyclone_backend.hpp"
#include "fastdds_backend.hpp"

namespace cooptraj::dds {
namespace {
constexpr int kMaxDomainId = 232;  // RTPS port mapping limit with the default port parameters
}  // namespace

std::unique_ptr<Participant> Participant::create(const ParticipantConfig& config) {
  if (config.domain_id < 0 || config.domain_id > kMaxDomainId) {
    throw ConfigError("DDS domain id " + std::to_string(config.domain_id) + " is outside 0.." +
                      std::to_string(kMaxDomainId));
  }
  switch (config.vendor) {
    case Vendor::kFastDds: return detail::create_fastdds_participant(config);
    case Vendor::kCycloneDds: return detail::create_cyclone_participant(config);
  }
  throw ConfigError("unknown DDS vendor");
}

}  // namespace cooptraj::dds
