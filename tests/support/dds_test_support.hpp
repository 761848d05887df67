#pragma once
// Loopback-only DDS participants for tests, and waiting helpers.

#include <chrono>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "cooptraj/dds/dds.hpp"

namespace cooptraj::testing {

/// A domain id for test number `n` that no other test uses at the same time.
/// COOPTRAJ_TEST_DOMAIN_BASE moves the whole range (default 20; ids stay <= 232).
inline int test_domain_id(int n) {
  int base = 20;
  if (const char* env = std::getenv("COOPTRAJ_TEST_DOMAIN_BASE")) base = std::atoi(env);
  return base + n;
}

/// The loopback test profile of a vendor.
inline dds::ParticipantConfig loopback_config(dds::Vendor vendor, int domain_id) {
  dds::ParticipantConfig config;
  config.vendor = vendor;
  config.domain_id = domain_id;
  const std::string dir = std::string(COOPTRAJ_SOURCE_DIR) + "/tests/dds/profiles/";
  config.config_file = dir + (vendor == dds::Vendor::kFastDds ? "fastdds_loopback.xml" : "cyclonedds_loopback.xml");
  config.fastdds_participant_profile = "cooptraj_test_loopback";
  config.participant_name = std::string("test_") + dds::to_string(vendor);
  return config;
}

inline std::unique_ptr<dds::Participant> loopback_participant(dds::Vendor vendor, int domain_id) {
  return dds::Participant::create(loopback_config(vendor, domain_id));
}

/// Polls `done` every 10 ms until it holds or `timeout` passes.
inline bool wait_until(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(30000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace cooptraj::testing
