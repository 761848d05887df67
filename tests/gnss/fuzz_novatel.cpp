// libFuzzer harness: arbitrary bytes through the framer and the NovAtel parsers
// (binary and ASCII), and each parser directly on the raw input.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "cooptraj/gnss/framer.hpp"
#include "cooptraj/gnss/novatel.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::gnss;
  const std::span<const std::uint8_t> bytes(data, size);
  (void)parse_novatel_binary(bytes);
  (void)parse_novatel_ascii(std::string_view(reinterpret_cast<const char*>(data), size));
  FramerConfig config;
  config.enable_nmea = false;
  Framer framer(config);
  // Feed in two uneven pieces so split messages are exercised.
  const std::size_t cut = size / 3;
  framer.push(bytes.first(cut));
  for (int pass = 0; pass < 2; ++pass) {
    while (auto frame = framer.next()) {
      if (frame->kind == FrameKind::kNovatelBinary || frame->kind == FrameKind::kNovatelBinaryShort) {
        (void)parse_novatel_binary(frame->bytes);
      } else {
        (void)parse_novatel_ascii(frame->text());
      }
    }
    if (pass == 0) framer.push(bytes.subspan(cut));
  }
  framer.finish();
  while (auto frame = framer.next()) (void)parse_novatel_binary(frame->bytes);
  return 0;
}
