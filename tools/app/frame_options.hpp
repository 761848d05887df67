#pragma once
/// @file frame_options.hpp
/// The map frame the offline commands take from `--frame utm|local_enu` and
/// `--origin-lat/--origin-lon/--origin-alt` (`--utm-zone`), as the server's
/// `map_frame` section describes it.

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "cooptraj/app/app.hpp"
#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/geodesy/geodesy.hpp"

namespace cooptraj::fusion {

/// The command's own help texts of the three origin options.
struct OriginHelp {
  std::string latitude, longitude, altitude;
};

/// Adds --origin-lat, --origin-lon and --origin-alt into `lat_deg`, `lon_deg`, `alt_m` (`Degrees`: a double or an
/// std::optional of one), each checked as a finite latitude [-90, 90], longitude [-180, 180] and altitude
/// [-10 km, 100 km].
template <typename Degrees>
void add_origin_options(CLI::App& cmd, Degrees& lat_deg, Degrees& lon_deg, double& alt_m, const OriginHelp& help) {
  cmd.add_option("--origin-lat", lat_deg, help.latitude)->check(app::finite_number(-90.0, 90.0));
  cmd.add_option("--origin-lon", lon_deg, help.longitude)->check(app::finite_number(-180.0, 180.0));
  cmd.add_option("--origin-alt", alt_m, help.altitude)->check(app::finite_number(-1e4, 1e5));
}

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
