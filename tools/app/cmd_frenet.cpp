// `fusion_server frenet`: Frenet coordinates, lanelet, lane and on-road flag for
// a CSV of points on a Lanelet2 map (see cmd_frenet.hpp).

#include "cmd_frenet.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/app/number_check.hpp"
#include "cooptraj/common/csv.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/enum_option.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "cooptraj/worldmodel/world_model.hpp"
#include "frame_options.hpp"

namespace cooptraj::fusion {

namespace {

namespace wm = cooptraj::worldmodel;

struct FrenetOptions {
  std::string map_path;
  std::string points_path;
  std::string out_path;
  bool latlon = false;
  std::optional<double> origin_lat_deg;
  std::optional<double> origin_lon_deg;
  double origin_alt_m = 0;
  geodesy::MapFrameConfig::Kind frame_kind = geodesy::MapFrameConfig::Kind::kUtm;
  int utm_zone = 0;
  std::string coordinates = "auto";
  double margin_m = wm::WorldModelConfig{}.on_road_margin_m;
  bool lenient = false;
  bool road_st = false;
};

std::optional<double> number(const std::string& text) {
  double value = 0;
  return parse_csv_number(text, value) ? std::optional<double>(value) : std::nullopt;
}

std::optional<std::size_t> column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  return std::nullopt;
}

std::string fixed(double value) {
  if (!std::isfinite(value)) return {};
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6f", value);
  return buffer;
}

wm::MapFileOptions load_options(const FrenetOptions& o) {
  wm::MapFileOptions options;
  options.lenient = o.lenient;
  options.reference_lines = o.road_st;
  // lat/lon on an OpenDRIVE map without an origin: its geoReference places it.
  options.enu_at_geo_reference = o.latlon && !o.origin_lat_deg;
  if (o.coordinates == "latlon") {
    options.coordinates = wm::OsmCoordinates::kLatLon;
  } else if (o.coordinates == "local") {
    options.coordinates = wm::OsmCoordinates::kLocalXY;
  } else if (o.coordinates != "auto") {
    throw ConfigError("--coordinates must be auto, latlon or local, not '" + o.coordinates + "'");
  }
  options.frame = origin_frame(o.origin_lat_deg, o.origin_lon_deg, o.origin_alt_m, o.frame_kind, o.utm_zone);
  return options;
}

/// ",road_id,road_s,road_t" of the road whose lanelet holds the point (empty off the road).
std::string road_st_columns(const wm::MapFile& map, const wm::LaneQuery& q, double x, double y) {
  if (q.lanelet_id == wm::kInvalidId) return ",,,";
  const std::string road = wm::attribute_or(map.map.lanelets[q.lanelet_index].attributes, "opendrive:road", "");
  const std::optional<std::size_t> index = map.opendrive->road_index(road);
  const std::optional<wm::opendrive::RoadCoordinates> st =
      index ? map.reference_lines->locate(*index, x, y) : std::nullopt;
  if (!st) return ",,,";
  return "," + road + "," + fixed(st->s_m) + "," + fixed(st->t_m);
}

int run_frenet(const FrenetOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  const wm::MapFile loaded = wm::load_map_file(o.map_path, load_options(o));
  for (const std::string& w : loaded.warnings) std::cerr << "warning: " << w << '\n';
  wm::WorldModelConfig config;
  config.on_road_margin_m = o.margin_m;
  const wm::WorldModel model(loaded.map, config);
  const auto loaded_at = std::chrono::steady_clock::now();
  if (o.latlon && !model.map().frame) {
    throw ConfigError("--latlon: map '" + o.map_path +
                      "' has local coordinates without a grid square or geoReference; give --origin-lat/--origin-lon");
  }

  std::ifstream in(o.points_path);
  if (!in) throw IoError("cannot open points '" + o.points_path + "'");
  std::ofstream out(o.out_path);
  if (!out) throw IoError("cannot write '" + o.out_path + "'");
  std::string line;
  std::size_t line_number = 0;
  if (!read_csv_record(in, line, &line_number)) throw ConfigError(o.points_path + ": empty file (a header is required)");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split_csv(line);
  const std::string first_name = o.latlon ? "lat" : "x";
  const std::string second_name = o.latlon ? "lon" : "y";
  // A table in the paper's format (pos_x_sv_m, pos_y_sv_m, heading_sv_m [deg]) serves as well.
  const bool paper_table = !o.latlon && !column(header, "x") && column(header, "pos_x_sv_m");
  const std::optional<std::size_t> c0 = column(header, paper_table ? "pos_x_sv_m" : first_name);
  const std::optional<std::size_t> c1 = column(header, paper_table ? "pos_y_sv_m" : second_name);
  if (!c0 || !c1) {
    throw ConfigError(o.points_path + ":1: header needs columns '" + first_name + "' and '" + second_name + "'" +
                      (o.latlon ? "" : " (use --latlon for lat,lon)"));
  }
  const std::optional<std::size_t> c_heading = column(header, "heading");
  const std::optional<std::size_t> c_heading_deg = column(header, paper_table ? "heading_sv_m" : "heading_deg");
  if (o.road_st && !loaded.reference_lines) {
    throw ConfigError("--road-st: map '" + o.map_path + "' is not OpenDRIVE (road s/t need its reference lines)");
  }
  out << line << ",lanelet_id,lane_id,total_lanes,s,d,on_road" << (o.road_st ? ",road_id,road_s,road_t" : "") << '\n';

  std::size_t rows = 0, written = 0, skipped = 0, on_road = 0;
  auto skip = [&](const std::string& why) {
    ++skipped;
    if (skipped <= 20) std::cerr << "warning: " << o.points_path << ':' << line_number << ": " << why << ", row skipped\n";
  };
  while (read_csv_record(in, line, &line_number)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    ++rows;
    const std::vector<std::string> fields = split_csv(line);
    if (fields.size() != header.size()) {
      skip(std::to_string(fields.size()) + " fields, header has " + std::to_string(header.size()));
      continue;
    }
    const std::optional<double> a = number(fields[*c0]);
    const std::optional<double> b = number(fields[*c1]);
    if (!a || !b) {
      skip("'" + fields[*c0] + "', '" + fields[*c1] + "' are not numbers");
      continue;
    }
    double heading = std::numeric_limits<double>::quiet_NaN();
    const std::optional<std::size_t> ch = c_heading ? c_heading : c_heading_deg;
    if (ch && !fields[*ch].empty()) {
      const std::optional<double> h = number(fields[*ch]);
      if (!h) {
        skip("heading '" + fields[*ch] + "' is not a number");
        continue;
      }
      heading = c_heading ? *h : *h * std::numbers::pi / 180.0;
    }
    double x = *a, y = *b;
    if (o.latlon) {
      const geodesy::GeoPoint geo{*a, *b, 0.0};
      const Result<Eigen::Vector3d> p = model.map().frame->try_to_map(geo);
      if (!p) {
        skip("cannot project: " + p.status().message());
        continue;
      }
      x = p->x();
      y = p->y();
      if (std::isfinite(heading)) heading = model.map().frame->map_yaw_from_enu_yaw(heading, geo);
    }
    const wm::LaneQuery q = model.query(x, y, heading);
    out << line << ',' << q.lanelet_id << ',' << q.lane_id << ',' << q.total_lanes << ',' << fixed(q.s_m) << ','
        << fixed(q.d_m) << ',' << (q.on_road ? 1 : 0);
    if (o.road_st) out << road_st_columns(loaded, q, x, y);
    out << '\n';
    ++written;
    on_road += q.on_road ? 1 : 0;
  }
  out.flush();
  if (!out) throw IoError("writing '" + o.out_path + "' failed");
  const auto done = std::chrono::steady_clock::now();
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::cerr << "frenet: " << loaded.summary << " (" << loaded.warnings.size() << " warnings) in "
            << ms(loaded_at - started) << " ms; " << rows << " rows, "
            << written << " written, " << skipped << " skipped, " << on_road << " on road, " << ms(done - loaded_at)
            << " ms\n";
  return exit_code::kOk;
}

}  // namespace

app::SubcommandAction add_frenet_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "frenet", "lanelet, lane, Frenet s/d and on-road flag for a CSV of points on a Lanelet2 or OpenDRIVE map");
  auto o = std::make_shared<FrenetOptions>();
  cmd->add_option("--map", o->map_path, "Lanelet2 OSM map (.osm) or OpenDRIVE map (.xodr)")->required();
  cmd->add_option("--points", o->points_path, "input CSV with a header: x,y[,heading] or lat,lon[,heading], or a table in the paper's format "
                  "(pos_x_sv_m, pos_y_sv_m, heading_sv_m)")
      ->required();
  cmd->add_option("--out", o->out_path, "output CSV: the input columns + lanelet_id,lane_id,total_lanes,s,d,on_road")
      ->required();
  cmd->add_flag("--latlon", o->latlon, "input columns are lat,lon [deg] (heading: ENU yaw [rad])");
  add_origin_options(*cmd, o->origin_lat_deg, o->origin_lon_deg, o->origin_alt_m,
                     {"map frame origin latitude [deg] (default: the map's own frame)",
                      "map frame origin longitude [deg]",
                      "map frame origin altitude [m] (default 0)"});
  app::add_enum_option(*cmd, "--frame", o->frame_kind, app::kMapFrameKindNames,
                       "map frame kind with --origin-*: utm (default) or local_enu");
  cmd->add_option("--utm-zone", o->utm_zone, "force a UTM zone (0 = the origin's standard zone)")
      ->check(app::integer_in(0, 60));
  cmd->add_option("--coordinates", o->coordinates, "OSM node coordinates: auto (default), latlon or local");
  cmd->add_option("--margin", o->margin_m, "on-road margin outside the lanelets [m] (default 0.5)")
      ->check(app::finite_number(0.0, 100.0));
  cmd->add_flag("--lenient", o->lenient, "load a malformed map: report its problems and use the rest");
  cmd->add_flag("--road-st", o->road_st,
                "OpenDRIVE: also road_id,road_s,road_t (s along the road's reference line as the file defines it, "
                "t left of it [m])");
  return [o]() { return run_frenet(*o); };
}

}  // namespace cooptraj::fusion
