// libFuzzer harness: candump -l lines and the reader never crash, and every
// accepted line formats back to a line that parses to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cooptraj/can/candump.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  cooptraj::can::CandumpReader reader(in);
  for (auto item = reader.next(); item.kind != cooptraj::can::CandumpReader::Item::Kind::kEnd; item = reader.next()) {
    if (item.kind != cooptraj::can::CandumpReader::Item::Kind::kFrame) continue;
    const auto again = cooptraj::can::parse_candump_line(cooptraj::can::format_candump_line(item.frame));
    if (!again || !(again.value() == item.frame)) std::abort();
  }
  return 0;
}
