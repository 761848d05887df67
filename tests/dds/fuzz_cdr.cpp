// libFuzzer harness: arbitrary bytes as a CDR sample off the network, through
// dds::decode_cdr, the Fast DDS reader's own deserialisation (the generated
// PubSubType and Fast CDR). The first byte picks the message type, the rest is
// the sample with its encapsulation header. A sample that does not decode is
// an error status with a message; one that decodes must encode again, and that
// encoding must decode to a message that encodes to the same bytes (the codec
// is stable after one trip: float32 fields and enums are already normalised).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "cooptraj/dds/dds.hpp"

namespace {
using namespace cooptraj;

void fail(const char* what) {
  std::fprintf(stderr, "fuzz_cdr invariant broken: %s\n", what);
  std::abort();
}

template <typename T>
void round_trip(std::span<const std::uint8_t> cdr) {
  const auto first = dds::decode_cdr<T>(cdr);
  if (!first) {
    if (first.status().message().empty()) fail("decode error without a message");
    return;
  }
  const auto encoded = dds::encode_cdr(*first);
  if (!encoded) fail("a decoded sample does not encode");
  const auto second = dds::decode_cdr<T>(*encoded);
  if (!second) fail("an encoded sample does not decode");
  const auto again = dds::encode_cdr(*second);
  if (!again || *again != *encoded) fail("the encoding is not stable after one round trip");
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::span<const std::uint8_t> cdr(data + 1, size - 1);
  switch (data[0] % 6) {
    case 0: round_trip<DetectionArray>(cdr); break;
    case 1: round_trip<EgoState>(cdr); break;
    case 2: round_trip<VehicleState>(cdr); break;
    case 3: round_trip<TrackArray>(cdr); break;
    case 4: round_trip<AgentStatus>(cdr); break;
    default: round_trip<CompressedImage>(cdr); break;
  }
  return 0;
}
