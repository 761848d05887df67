// Writes fuzz_cdr's seed corpus into the folder given as its argument: the
// CDR encoding of every message type's sample message (tests/support), each
// prefixed with the type byte fuzz_cdr reads first. Made at build time, so the
// seeds follow the IDL.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "cooptraj/dds/dds.hpp"
#include "sample_messages.hpp"

namespace {
using namespace cooptraj;

bool write_seed(const std::filesystem::path& folder, std::uint8_t type, const std::string& name,
                const Result<std::vector<std::uint8_t>>& cdr) {
  if (!cdr) {
    std::fprintf(stderr, "cdr_fuzz_seeds: %s: %s\n", name.c_str(), cdr.status().to_string().c_str());
    return false;
  }
  std::ofstream out(folder / name, std::ios::binary | std::ios::trunc);
  out.put(static_cast<char>(type));
  out.write(reinterpret_cast<const char*>(cdr->data()), static_cast<std::streamsize>(cdr->size()));
  if (!out) {
    std::fprintf(stderr, "cdr_fuzz_seeds: cannot write %s\n", (folder / name).c_str());
    return false;
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: cdr_fuzz_seeds FOLDER\n");
    return 2;
  }
  const std::filesystem::path folder = argv[1];
  std::filesystem::create_directories(folder);
  bool ok = true;
  for (std::uint32_t seq : {1u, 2u}) {
    const std::string n = std::to_string(seq);
    ok &= write_seed(folder, 0, "detection_array_" + n, dds::encode_cdr(testing::sample_detection_array(seq)));
    ok &= write_seed(folder, 1, "ego_state_" + n, dds::encode_cdr(testing::sample_ego_state(seq)));
    ok &= write_seed(folder, 2, "vehicle_state_" + n, dds::encode_cdr(testing::sample_vehicle_state(seq)));
    ok &= write_seed(folder, 3, "track_array_" + n, dds::encode_cdr(testing::sample_track_array(seq)));
    ok &= write_seed(folder, 4, "agent_status_" + n, dds::encode_cdr(testing::sample_agent_status(seq)));
    ok &= write_seed(folder, 5, "compressed_image_" + n, dds::encode_cdr(testing::sample_compressed_image(seq, 64)));
  }
  return ok ? 0 : 1;
}
