#pragma once
/// @file number_check.hpp
/// Command-line checks for numbers. CLI11's Range and PositiveNumber compare
/// with < and >, which NaN passes, and take "inf" and 1e308 as numbers; these
/// refuse anything that is not a finite number in the range, and a negative
/// integer for an unsigned option (which would wrap), naming the range:
/// "--duration: must be a finite number in (0, 86400] (got nan)".

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

namespace cooptraj::app {

/// A finite number in [min, max], or in (min, max] when `min_exclusive`.
[[nodiscard]] inline CLI::Validator finite_number(double min, double max, bool min_exclusive = false) {
  char bounds[96];
  std::snprintf(bounds, sizeof bounds, "%s%g, %g]", min_exclusive ? "(" : "[", min, max);
  const std::string range = bounds;
  return CLI::Validator(
      [min, max, min_exclusive, range](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(text.c_str(), &end);
        const bool parsed = end != text.c_str() && *end == '\0' && errno == 0;
        const bool in_range = parsed && std::isfinite(v) && (min_exclusive ? v > min : v >= min) && v <= max;
        return in_range ? std::string() : "must be a finite number in " + range + " (got " + text + ")";
      },
      "NUMBER in " + range);
}

/// A finite number above `min` (exclusive) and at most `max`.
[[nodiscard]] inline CLI::Validator finite_above(double min, double max = std::numeric_limits<double>::max()) {
  return finite_number(min, max, true);
}

/// An integer in [min, max], written in decimal ("-1" for an unsigned option is refused, not wrapped).
[[nodiscard]] inline CLI::Validator integer_in(long long min, long long max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(text.c_str(), &end, 10);
        const bool parsed = end != text.c_str() && *end == '\0' && errno == 0;
        return parsed && v >= min && v <= max ? std::string()
                                             : "must be an integer in " + range + " (got " + text + ")";
      },
      "INTEGER in " + range);
}

}  // namespace cooptraj::app
