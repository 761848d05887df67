// The other process of test_dds_security: a loopback participant that
// publishes marked DetectionArrays on cooptraj/detections every 50 ms (Cyclone
// DDS delivers between participants of one process without the network and
// loads one security set-up per domain and process, so agents, intruders and
// the capture need a process of their own).
//
//   dds_security_peer VENDOR DOMAIN PKI_DIR NAME|none FRAME_ID SECONDS
//
// NAME is a participant of the PKI (none: no security). Prints "writer refused:
// <why>" and exits 3 when DDS refuses the writer (no publish permission), else
// publishes until SECONDS pass and exits 0.

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "cooptraj/common/error.hpp"
#include "cooptraj/dds/dds.hpp"
#include "dds_security_support.hpp"
#include "dds_test_support.hpp"

int main(int argc, char** argv) {
  using namespace cooptraj;
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s VENDOR DOMAIN PKI_DIR NAME|none FRAME_ID SECONDS\n", argv[0]);
    return 2;
  }
  try {
    dds::ParticipantConfig config = testing::loopback_config(dds::parse_vendor(argv[1]), std::stoi(argv[2]));
    const std::string name = argv[4];
    if (name != "none") config.security = testing::security_for(argv[3], name);
    const std::string frame_id = argv[5];
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::stod(argv[6]));
    auto participant = dds::Participant::create(config);
    std::unique_ptr<dds::Publisher<DetectionArray>> publisher;
    try {
      publisher = std::make_unique<dds::Publisher<DetectionArray>>(*participant, topics::kDetections,
                                                                   dds::QosProfile::kReliable);
    } catch (const DdsError& e) {
      std::printf("writer refused: %s\n", e.what());
      std::fflush(stdout);
      return 3;
    }
    for (std::uint32_t seq = 0; std::chrono::steady_clock::now() < until; ++seq) {
      (void)publisher->publish(testing::marked_detections(seq, frame_id));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::printf("published, matched readers: %d\n", publisher->matched_readers());
    return 0;
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    return 1;
  }
}
