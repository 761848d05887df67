// load_opendrive: parse, build the lanelets, place them in the map frame
// (geoReference through PROJ, or the inertial plane as the map plane).

#include <proj.h>

#include <cmath>
#include <sstream>

#include "cooptraj/common/error.hpp"
#include "cooptraj/worldmodel/opendrive.hpp"

namespace cooptraj::worldmodel::opendrive {

namespace {

/// The definition without its vertical datum (grids are not installed, and
/// heights stay the file's z) and without CRS-only flags.
std::string horizontal_definition(const std::string& text) {
  std::istringstream in(text);
  std::string token, out;
  while (in >> token) {
    if (token.rfind("+geoidgrids=", 0) == 0 || token.rfind("+vunits=", 0) == 0 || token == "+no_defs" ||
        token == "+type=crs" || token == "+wktext") {
      continue;
    }
    out += (out.empty() ? "" : " ") + token;
  }
  return out;
}

}  // namespace

struct GeoReference::Impl {
  PJ_CONTEXT* context = nullptr;
  PJ* projection = nullptr;
  bool inverse = true;  ///< a "+proj=" operation runs inverse; a CRS-to-WGS84 pipeline forward
  std::string definition;
  Header header;
  ~Impl() {
    if (projection) proj_destroy(projection);
    if (context) proj_context_destroy(context);
  }
};

GeoReference::GeoReference(const Header& header) : impl_(std::make_unique<Impl>()) {
  if (header.geo_reference.empty()) throw ConfigError("the OpenDRIVE header has no <geoReference>");
  impl_->header = header;
  impl_->definition = horizontal_definition(header.geo_reference);
  impl_->context = proj_context_create();
  proj_log_level(impl_->context, PJ_LOG_NONE);
  if (impl_->definition.rfind("+proj=", 0) == 0 || impl_->definition.rfind("proj=", 0) == 0) {
    impl_->projection = proj_create(impl_->context, impl_->definition.c_str());
    impl_->inverse = true;
    if (impl_->projection && !proj_angular_output(impl_->projection, PJ_INV)) {
      proj_destroy(impl_->projection);
      impl_->projection = nullptr;
    }
  } else {  // EPSG code or WKT: a CRS, transformed to geographic WGS 84 (needs proj.db)
    PJ* raw = proj_create_crs_to_crs(impl_->context, impl_->definition.c_str(), "EPSG:4326", nullptr);
    if (raw) {
      impl_->projection = proj_normalize_for_visualization(impl_->context, raw);
      proj_destroy(raw);
    }
    impl_->inverse = false;
  }
  if (!impl_->projection) {
    const int code = proj_context_errno(impl_->context);
    throw ConfigError("geoReference '" + header.geo_reference + "' is not a projection PROJ can invert" +
                      (code != 0 ? std::string(" (") + proj_context_errno_string(impl_->context, code) + ")" : ""));
  }
}

GeoReference::~GeoReference() = default;
GeoReference::GeoReference(GeoReference&&) noexcept = default;
GeoReference& GeoReference::operator=(GeoReference&&) noexcept = default;

const std::string& GeoReference::definition() const noexcept { return impl_->definition; }

Result<geodesy::GeoPoint> GeoReference::to_geo(const Eigen::Vector3d& inertial) const {
  const Header& h = impl_->header;
  const double c = std::cos(h.offset_hdg);
  const double s = std::sin(h.offset_hdg);
  const double x = c * inertial.x() - s * inertial.y() + h.offset_x;
  const double y = s * inertial.x() + c * inertial.y() + h.offset_y;
  const double z = inertial.z() + h.offset_z;
  proj_errno_reset(impl_->projection);
  const PJ_COORD out = proj_trans(impl_->projection, impl_->inverse ? PJ_INV : PJ_FWD, proj_coord(x, y, z, 0));
  if (proj_errno(impl_->projection) != 0 || !std::isfinite(out.xyz.x) || !std::isfinite(out.xyz.y)) {
    std::ostringstream m;
    m << "geoReference cannot invert (" << x << ", " << y << ")";
    return Status(StatusCode::kInvalidArgument, m.str());
  }
  if (impl_->inverse) return geodesy::GeoPoint{proj_todeg(out.lp.phi), proj_todeg(out.lp.lam), z};
  return geodesy::GeoPoint{out.xy.y, out.xy.x, z};  // normalized for visualisation: lon, lat in degrees
}

std::string LoadResult::summary() const {
  std::ostringstream out;
  out << document.roads.size() << " roads, " << document.junctions.size() << " junctions; " << build.summary()
      << "; placement: " << placement_note;
  const std::string ignored = parse.summary();
  if (!ignored.empty()) out << "; " << ignored;
  return out.str();
}

LoadResult load_opendrive(std::string_view xml_text, const LoadOptions& options) {
  LoadResult result;
  ParseOptions parse_options;
  parse_options.source_name = options.source_name;
  result.document = parse(xml_text, parse_options, result.parse);
  result.map = build_lanelets(result.document, options.lanelets, result.build);

  std::optional<geodesy::MapFrameConfig> frame_config = options.frame;
  if (!frame_config && options.enu_at_geo_reference) {
    if (result.document.header.geo_reference.empty()) {
      throw ConfigError(options.source_name + ": no <geoReference> to place the map by; give a map origin");
    }
    const GeoReference geo(result.document.header);
    const Result<geodesy::GeoPoint> origin = geo.to_geo({0, 0, 0});
    if (!origin) throw ConfigError(options.source_name + ": " + origin.status().message());
    frame_config = geodesy::MapFrameConfig{geodesy::MapFrameConfig::Kind::kLocalEnu, *origin, 0, true};
  }
  std::vector<ReferenceLines::Line> lines;
  if (options.reference_lines) lines = ReferenceLines::sample(result.document);
  const auto keep_lines = [&] {
    if (options.reference_lines) result.reference_lines.emplace(std::move(lines));
  };
  if (!frame_config) {
    if (options.placement == Placement::kGeoReference) {
      throw ConfigError(options.source_name + ": placement by geoReference needs a map frame");
    }
    result.placement_used = Placement::kOrigin;
    result.placement_note = "inertial coordinates (no map frame)";
    keep_lines();
    return result;
  }
  const geodesy::MapFrame frame(*frame_config);
  result.map.frame = frame;
  std::optional<GeoReference> geo;
  const bool by_geo = options.placement != Placement::kOrigin || (!options.frame && options.enu_at_geo_reference);
  if (by_geo && !result.document.header.geo_reference.empty()) {
    try {
      geo.emplace(result.document.header);
    } catch (const ConfigError& e) {
      if (options.placement == Placement::kGeoReference) throw ConfigError(options.source_name + ": " + e.what());
      result.placement_note = std::string(e.what()) + "; ";
    }
  }
  if (!geo) {
    if (options.placement == Placement::kGeoReference) {
      throw ConfigError(options.source_name + ": placement by geoReference, but the file has no <geoReference>");
    }
    result.placement_used = Placement::kOrigin;
    result.placement_note += "inertial plane = map plane (map origin at inertial 0, 0)";
    keep_lines();
    return result;
  }
  result.placement_used = Placement::kGeoReference;
  result.placement_note = "geoReference '" + geo->definition() + "'";
  const auto place = [&](const Eigen::Vector3d& p) {
    const Result<geodesy::GeoPoint> g = geo->to_geo(p);
    const Result<Eigen::Vector3d> m = g ? frame.try_to_map(*g) : Result<Eigen::Vector3d>(g.status());
    if (!m) {
      std::ostringstream msg;
      msg << options.source_name << ": point (" << p.x() << ", " << p.y() << ") cannot be placed in the map frame by "
          << "the geoReference: " << m.status().message() << " (placement by origin puts the file's x/y plane at "
          << "the map origin instead)";
      throw ConfigError(msg.str());
    }
    return *m;
  };
  for (MapPoint& p : result.map.points) {
    const Eigen::Vector3d m = place({p.x_m, p.y_m, p.z_m});
    p.x_m = m.x();
    p.y_m = m.y();
    p.z_m = m.z();
  }
  for (ReferenceLines::Line& line : lines) {
    for (std::size_t i = 0; i < line.points.size(); ++i) {
      // The direction through a point 1 m ahead (the projection turns and scales it).
      const Eigen::Vector2d p = line.points[i];
      const Eigen::Vector2d ahead = p + Eigen::Vector2d(std::cos(line.heading[i]), std::sin(line.heading[i]));
      line.points[i] = place({p.x(), p.y(), 0.0}).head<2>();
      const Eigen::Vector2d d = place({ahead.x(), ahead.y(), 0.0}).head<2>() - line.points[i];
      line.heading[i] = std::atan2(d.y(), d.x());
    }
  }
  keep_lines();
  return result;
}

}  // namespace cooptraj::worldmodel::opendrive
