#pragma once
/// @file nmea.hpp
/// NMEA 0183 sentences with checksum: GGA, RMC, VTG, HDT, GST, ZDA from any
/// talker (GP, GN, GL, GA, GB, ...). Times are UTC; GGA / GST carry only a
/// time of day, so the date comes from the last RMC / ZDA seen (`NmeaContext`),
/// rolled over at midnight; without a date a sample carries no sensor time.
///
/// Conventions: RMC/VTG speed over ground (knots) and true track give the
/// horizontal ENU velocity (no vertical velocity); HDT true heading -> ENU yaw;
/// GST 1-sigma error ellipse -> ENU position covariance; GGA altitude is MSL,
/// height above the ellipsoid = altitude + geoid separation (NaN when the
/// separation field is empty).
///
/// GGA quality -> FixQuality: 0 none, 1 single, 2 and 3 (PPS) DGPS, 4 RTK fixed,
/// 5 RTK float, 6 dead reckoning, 7 (manual) and 8 (simulator) none; a fix
/// with the satellites-used field 0 is none.
/// RMC status V, VTG / RMC mode N -> none.

#include <cstdint>
#include <string_view>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/gnss/sample.hpp"

namespace cooptraj::gnss {

/// Options of the NMEA parser.
struct NmeaConfig {
  bool require_checksum = true;  ///< false: accept sentences without "*hh" (a wrong one is always rejected)
  int century_pivot = 80;        ///< RMC two-digit years below this are 20yy, else 19yy
};

/// The date state carried between sentences of one stream.
struct NmeaContext {
  bool has_date = false;
  std::int64_t day_unix = 0;         ///< days since 1970-01-01 of the last date seen
  std::int64_t last_ns_of_day = 0;   ///< time of day that came with it [ns]
};

/// Decodes one sentence ("$..*hh", line end optional) and updates `context`.
/// kInvalidArgument: bad checksum / malformed field; kTruncated: too few fields;
/// kNotFound: a valid sentence of an unsupported type (GSA, GSV, TXT, P...).
[[nodiscard]] Result<GnssSample> parse_nmea(std::string_view sentence, NmeaContext& context,
                                            const NmeaConfig& config = {});

}  // namespace cooptraj::gnss
