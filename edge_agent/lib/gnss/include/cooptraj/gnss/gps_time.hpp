#pragma once
/// @file gps_time.hpp
/// GPS time <-> Unix UTC time. GPS time starts 1980-01-06T00:00:00Z and has no
/// leap seconds; UTC = GPS - (GPS-UTC offset). The offset comes from a table
/// of the leap seconds inserted since 1980 (18 s since 2017-01-01), so old
/// captures convert right; a receiver-reported offset (NovAtel TIME) can
/// override it.

#include <cstdint>
#include <optional>
#include <span>

#include "cooptraj/common/time.hpp"

namespace cooptraj::gnss {

/// Seconds in a GPS week.
inline constexpr std::int64_t kSecondsPerGpsWeek = 604'800;
/// The GPS epoch 1980-01-06T00:00:00Z as Unix time [s].
inline constexpr std::int64_t kGpsEpochUnixSeconds = 315'964'800;

/// One leap second step: from `utc_unix_s` on (UTC), GPS - UTC = `gps_minus_utc_s`.
struct LeapSecondEntry {
  std::int64_t utc_unix_s;
  int gps_minus_utc_s;
};

/// The IERS leap seconds since the GPS epoch (IERS Bulletin C; no leap second
/// announced after 2017-01-01 as of this table).
[[nodiscard]] std::span<const LeapSecondEntry> leap_second_table() noexcept;

/// GPS - UTC [s] at a UTC instant (0 before 1981-07-01).
[[nodiscard]] int gps_minus_utc_at_utc(TimestampNs utc_unix_ns) noexcept;
/// GPS - UTC [s] at a GPS instant given as ns since the GPS epoch.
[[nodiscard]] int gps_minus_utc_at_gps(std::int64_t gps_ns) noexcept;

/// Unix UTC time [ns] of GPS week + seconds of week; `gps_minus_utc_s`
/// overrides the table when set. No range check: callers validate week and
/// seconds (see `valid_gps_week_seconds`).
[[nodiscard]] TimestampNs unix_ns_from_gps(int week, double seconds_of_week,
                                           std::optional<int> gps_minus_utc_s = std::nullopt) noexcept;
/// Same from ns since the GPS epoch.
[[nodiscard]] TimestampNs unix_ns_from_gps_ns(std::int64_t gps_ns,
                                              std::optional<int> gps_minus_utc_s = std::nullopt) noexcept;
/// GPS ns since the GPS epoch of a Unix UTC instant (table offset).
[[nodiscard]] std::int64_t gps_ns_from_unix_ns(TimestampNs utc_unix_ns) noexcept;
/// True for week in [0, 10000) and seconds in [0, 604800).
[[nodiscard]] bool valid_gps_week_seconds(int week, double seconds_of_week) noexcept;

/// Days since 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's algorithm).
[[nodiscard]] std::int64_t days_from_civil(int year, unsigned month, unsigned day) noexcept;
/// Unix UTC ns of a calendar date and time of day [ns since midnight].
[[nodiscard]] TimestampNs unix_ns_from_utc(int year, unsigned month, unsigned day, std::int64_t ns_of_day) noexcept;

}  // namespace cooptraj::gnss
