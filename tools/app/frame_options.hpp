#pragma once
/// @file frame_options.hpp
/// The map frame the offline commands take from `--frame utm|local_enu` and
/// `--origin-lat/--origin-lon/--origin-alt` (`--utm-zone`), as the server's
/// `map_frame` section describes it.

#include <optional>
#include <string>

#include "cooptraj/app/app.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace cooptraj::fusion {

/// The frame at the given origin, or nullopt when no origin is given.
/// @throws ConfigError for half an origin.
inline std::optional<geodesy::MapFrameConfig> origin_frame(const std::optional<double>& lat_deg,
                                                           const std::optional<double>& lon_deg, double alt_m,
                                                           geodesy::MapFrameConfig::Kind kind, int utm_zone = 0) {
  if (lat_deg.has_value() != lon_deg.has_value()) throw ConfigError("--origin-lat and --origin-lon go together");
  if (!lat_deg) return std::nullopt;
  geodesy::MapFrameConfig frame;
  frame.kind = kind;
  frame.origin = {*lat_deg, *lon_deg, alt_m};
  frame.utm_zone = utm_zone;
  return frame;
}

}  // namespace cooptraj::fusion
