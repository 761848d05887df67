#include "cooptraj/gnss/gps_time.hpp"

#include <array>
#include <cmath>

namespace cooptraj::gnss {
namespace {

constexpr std::int64_t kDay = 86'400;

constexpr std::int64_t civil(int y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const auto yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// IERS Bulletin C: the UTC dates from which GPS - UTC took each value.
constexpr std::array<LeapSecondEntry, 18> kLeapSeconds = {{
    {civil(1981, 7, 1) * kDay, 1},  {civil(1982, 7, 1) * kDay, 2},  {civil(1983, 7, 1) * kDay, 3},
    {civil(1985, 7, 1) * kDay, 4},  {civil(1988, 1, 1) * kDay, 5},  {civil(1990, 1, 1) * kDay, 6},
    {civil(1991, 1, 1) * kDay, 7},  {civil(1992, 7, 1) * kDay, 8},  {civil(1993, 7, 1) * kDay, 9},
    {civil(1994, 7, 1) * kDay, 10}, {civil(1996, 1, 1) * kDay, 11}, {civil(1997, 7, 1) * kDay, 12},
    {civil(1999, 1, 1) * kDay, 13}, {civil(2006, 1, 1) * kDay, 14}, {civil(2009, 1, 1) * kDay, 15},
    {civil(2012, 7, 1) * kDay, 16}, {civil(2015, 7, 1) * kDay, 17}, {civil(2017, 1, 1) * kDay, 18},
}};
static_assert(civil(1980, 1, 6) * kDay == kGpsEpochUnixSeconds);

}  // namespace

std::span<const LeapSecondEntry> leap_second_table() noexcept { return kLeapSeconds; }

std::int64_t days_from_civil(int year, unsigned month, unsigned day) noexcept { return civil(year, month, day); }

TimestampNs unix_ns_from_utc(int year, unsigned month, unsigned day, std::int64_t ns_of_day) noexcept {
  return civil(year, month, day) * kDay * kNsPerSecond + ns_of_day;
}

int gps_minus_utc_at_utc(TimestampNs utc_unix_ns) noexcept {
  // Floor division so instants before 1970 stay ordered.
  const std::int64_t s = utc_unix_ns >= 0 ? utc_unix_ns / kNsPerSecond : -((-utc_unix_ns - 1) / kNsPerSecond) - 1;
  int offset = 0;
  for (const auto& e : kLeapSeconds) {
    if (s >= e.utc_unix_s) offset = e.gps_minus_utc_s;
  }
  return offset;
}

int gps_minus_utc_at_gps(std::int64_t gps_ns) noexcept {
  const std::int64_t gps_unix_s =
      (gps_ns >= 0 ? gps_ns / kNsPerSecond : -((-gps_ns - 1) / kNsPerSecond) - 1) + kGpsEpochUnixSeconds;
  int offset = 0;
  for (const auto& e : kLeapSeconds) {
    // The step happens at UTC e.utc_unix_s, which is GPS e.utc_unix_s + new offset.
    if (gps_unix_s >= e.utc_unix_s + e.gps_minus_utc_s) offset = e.gps_minus_utc_s;
  }
  return offset;
}

TimestampNs unix_ns_from_gps_ns(std::int64_t gps_ns, std::optional<int> gps_minus_utc_s) noexcept {
  const int offset = gps_minus_utc_s ? *gps_minus_utc_s : gps_minus_utc_at_gps(gps_ns);
  return gps_ns + (kGpsEpochUnixSeconds - offset) * kNsPerSecond;
}

TimestampNs unix_ns_from_gps(int week, double seconds_of_week, std::optional<int> gps_minus_utc_s) noexcept {
  // Integer ms/ns split keeps the stamp exact for NovAtel's millisecond times.
  const double whole = std::floor(seconds_of_week);
  const auto frac_ns = static_cast<std::int64_t>(std::llround((seconds_of_week - whole) * 1e9));
  const std::int64_t gps_ns = (static_cast<std::int64_t>(week) * kSecondsPerGpsWeek + static_cast<std::int64_t>(whole)) *
                                  kNsPerSecond + frac_ns;
  return unix_ns_from_gps_ns(gps_ns, gps_minus_utc_s);
}

std::int64_t gps_ns_from_unix_ns(TimestampNs utc_unix_ns) noexcept {
  return utc_unix_ns + (gps_minus_utc_at_utc(utc_unix_ns) - kGpsEpochUnixSeconds) * kNsPerSecond;
}

bool valid_gps_week_seconds(int week, double seconds_of_week) noexcept {
  return week >= 0 && week < 10000 && std::isfinite(seconds_of_week) && seconds_of_week >= 0.0 &&
         seconds_of_week < static_cast<double>(kSecondsPerGpsWeek);
}

}  // namespace cooptraj::gnss
