// libFuzzer harness: cannelloni datagrams never crash the decoder or the
// receiver, and the frames of any datagram (those before a fault included)
// encode and decode back to the same frames.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <vector>

#include "cooptraj/can/cannelloni.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace cn = cooptraj::can::cannelloni;
  const std::span<const std::uint8_t> bytes(data, size);
  cn::Receiver receiver;
  const cn::DecodedDatagram d = receiver.decode(bytes);
  if (d.frames.size() > d.count) std::abort();
  if ((d.fault == cn::Fault::kNone) != d.status().is_ok()) std::abort();
  std::uint8_t sequence = d.sequence;
  const auto again = cn::encode_datagrams(d.frames, sequence, 1 << 20);
  if (!again) std::abort();
  std::vector<cooptraj::can::CanFrame> back;
  for (const std::vector<std::uint8_t>& datagram : again.value()) {
    const cn::DecodedDatagram one = cn::decode_datagram(datagram);
    if (one.fault != cn::Fault::kNone) std::abort();
    back.insert(back.end(), one.frames.begin(), one.frames.end());
  }
  if (back != d.frames) std::abort();
  return 0;
}
