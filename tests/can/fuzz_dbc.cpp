// libFuzzer harness: the DBC parser either parses or throws DbcError, and
// decoding frames built from the input with the parsed database never crashes.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  try {
    const cooptraj::can::DbcDatabase db = cooptraj::can::parse_dbc(in, "fuzz.dbc");
    const cooptraj::can::DbcDecoder decoder(db);
    for (const cooptraj::can::DbcMessage& m : db.messages) {
      cooptraj::can::CanFrame frame;
      frame.id = m.id;
      frame.extended = m.extended;
      frame.fd = true;
      frame.len = static_cast<std::uint8_t>(m.dlc <= 64 ? m.dlc : 64);
      for (std::size_t i = 0; i < frame.len; ++i) frame.data[i] = size > 0 ? data[(i * 7 + m.id) % size] : 0;
      (void)decoder.decode(frame);
    }
  } catch (const cooptraj::can::DbcError&) {
  }
  return 0;
}
