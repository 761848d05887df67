#pragma once
/// @file text.hpp
/// The UTF-8 byte-order mark that editors (Excel, Notepad) put before a text
/// file: every text reader of the project passes over it with these.

#include <istream>
#include <string>
#include <string_view>

namespace cooptraj {

/// EF BB BF.
inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

/// `text` without a leading byte-order mark.
[[nodiscard]] inline std::string_view strip_utf8_bom(std::string_view text) noexcept {
  return text.starts_with(kUtf8Bom) ? text.substr(kUtf8Bom.size()) : text;
}

/// Removes a leading byte-order mark from `text`; true when there was one.
inline bool erase_utf8_bom(std::string& text) {
  if (!text.starts_with(kUtf8Bom)) return false;
  text.erase(0, kUtf8Bom.size());
  return true;
}

/// Consumes a byte-order mark at the read position of `in` (else leaves it where it was); true when there was one.
inline bool skip_utf8_bom(std::istream& in) {
  for (std::size_t i = 0; i < kUtf8Bom.size(); ++i) {
    if (in.peek() != static_cast<unsigned char>(kUtf8Bom[i])) {
      in.clear();
      for (std::size_t k = 0; k < i; ++k) in.unget();
      return false;
    }
    in.get();
  }
  return true;
}

}  // namespace cooptraj
