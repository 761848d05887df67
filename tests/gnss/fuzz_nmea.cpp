// libFuzzer harness: arbitrary bytes through the framer and the NMEA parser
// (with a date context carried across sentences), and the parser directly.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "cooptraj/gnss/framer.hpp"
#include "cooptraj/gnss/nmea.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::gnss;
  NmeaContext context;
  NmeaConfig lax;
  lax.require_checksum = false;
  (void)parse_nmea(std::string_view(reinterpret_cast<const char*>(data), size), context, lax);
  FramerConfig config;
  config.enable_novatel = false;
  config.nmea_require_checksum = false;
  Framer framer(config);
  framer.push(std::span<const std::uint8_t>(data, size));
  framer.finish();
  while (auto frame = framer.next()) (void)parse_nmea(frame->text(), context, lax);
  return 0;
}
