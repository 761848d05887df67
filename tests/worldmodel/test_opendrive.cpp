// OpenDRIVE maps against an independent evaluation of the .xodr formulas
// (xodr_reference.hpp, written apart from the reader): lane borders within the
// chord tolerance, every declared lane link a lanelet successor, lane counts,
// lane queries on sampled points, the OSM conversion, and malformed files.
// The real maps are ../shared/data/maps/opendrive/*.xodr (skipped visibly when absent).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "cooptraj/common/error.hpp"
#include "cooptraj/sim/freeway.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "cooptraj/worldmodel/opendrive.hpp"
#include "cooptraj/worldmodel/osm.hpp"
#include "cooptraj/worldmodel/world_model.hpp"
#include "test_fixtures.hpp"
#include "xodr_grid.hpp"
#include "xodr_reference.hpp"

namespace cooptraj::worldmodel {
namespace {

namespace odr = opendrive;
namespace ref = cooptraj::test::xodr;

/// An OpenDRIVE document around `roads`.
std::string document(const std::string& roads, const std::string& header = "<header revMajor='1' revMinor='6'/>") {
  return "<?xml version='1.0'?>\n<OpenDRIVE>\n" + header + "\n" + roads + "\n</OpenDRIVE>\n";
}

const std::vector<std::string> kMaps = {
    "carla_Town01", "e6mini", "fabriksgatan", "highway_example_with_merge_and_split", "jolengatan", "soderleden",
    "straight_500m_signs",
    // synthetic city grids (tests/support/xodr_grid.hpp), no file needed
    "grid_4x4_curved", "grid_3x5_lht", "grid_2x6_three_lanes", "every_feature"};

/// One road with every geometry kind (line, spirals, arc, poly3, paramPoly3 in both pRange modes), laneOffset,
/// elevation, superelevation, a width polynomial, a border-only lane and a lane opening in a second section.
/// Record starts are chained with the reference evaluator so the line is continuous.
std::string every_feature_road() {
  using G = ref::detail::Geometry;
  std::vector<std::pair<G, std::string>> records;
  const auto add = [&](G g, const std::string& element) { records.emplace_back(g, element); };
  G g;
  g.x = 10;
  g.y = -5;
  g.hdg = 0.4;
  const auto next = [&](G::Kind kind, double length) {
    if (!records.empty()) {
      const G& last = records.back().first;
      const Eigen::Vector3d end = ref::detail::eval_geometry(last, last.length);
      g = G{};
      g.s = last.s + last.length;
      g.x = end.x();
      g.y = end.y();
      g.hdg = end.z();
    }
    g.kind = kind;
    g.length = length;
    return g;
  };
  add(next(G::Kind::Line, 20), "<line/>");
  G sp = next(G::Kind::Spiral, 30);
  sp.k0 = 0;
  sp.k1 = 0.02;
  add(sp, "<spiral curvStart='0' curvEnd='0.02'/>");
  G arc = next(G::Kind::Arc, 25);
  arc.k0 = 0.02;
  add(arc, "<arc curvature='0.02'/>");
  G sp2 = next(G::Kind::Spiral, 30);
  sp2.k0 = 0.02;
  sp2.k1 = -0.01;
  add(sp2, "<spiral curvStart='0.02' curvEnd='-0.01'/>");
  G p3 = next(G::Kind::Poly3, 40);
  p3.c = 0.002;
  p3.d = -0.00003;
  add(p3, "<poly3 a='0' b='0' c='0.002' d='-0.00003'/>");
  G pn = next(G::Kind::ParamPoly3, 35);
  pn.bu = 35;
  pn.cv = 4;
  pn.dv = -1.5;
  pn.normalized = true;
  add(pn, "<paramPoly3 aU='0' bU='35' cU='0' dU='0' aV='0' bV='0' cV='4' dV='-1.5' pRange='normalized'/>");
  G pa = next(G::Kind::ParamPoly3, 30);
  pa.bu = 1;
  pa.cv = -0.004;
  pa.dv = 0.0001;
  pa.normalized = false;
  add(pa, "<paramPoly3 aU='0' bU='1' cU='0' dU='0' aV='0' bV='0' cV='-0.004' dV='0.0001' pRange='arcLength'/>");
  std::ostringstream x;
  x.precision(17);
  const double length = records.back().first.s + records.back().first.length;
  x << "<road id='3' length='" << length << "' junction='-1'><planView>";
  for (const auto& [r, element] : records) {
    x << "<geometry s='" << r.s << "' x='" << r.x << "' y='" << r.y << "' hdg='" << r.hdg << "' length='" << r.length
      << "'>" << element << "</geometry>";
  }
  x << "</planView><elevationProfile><elevation s='0' a='2' b='0.01' c='0' d='0'/></elevationProfile>"
       "<lateralProfile><superelevation s='0' a='0' b='0' c='0' d='0'/><superelevation s='50' a='0.02' b='0' "
       "c='0' d='0'/></lateralProfile><lanes><laneOffset s='0' a='0.2' b='0.001' c='0' d='0'/>"
       "<laneSection s='0'><left><lane id='1' type='driving'><width sOffset='0' a='3.0' b='0' c='0.0001' d='0'/>"
       "</lane></left><center><lane id='0' type='none'/></center><right><lane id='-1' type='driving'><link>"
       "<successor id='-1'/></link><width sOffset='0' a='3.5' b='0' c='-0.00005' d='0'/></lane>"
       "<lane id='-2' type='shoulder'><link><successor id='-2'/></link><border sOffset='0' a='-6.0' b='-0.01' c='0' "
       "d='0'/></lane></right></laneSection>"
       "<laneSection s='120'><left><lane id='1' type='driving'><width sOffset='0' a='4.44' b='0.024' c='0.0001' "
       "d='0'/></lane></left><center><lane id='0' type='none'/></center><right><lane id='-1' type='driving'><link>"
       "<predecessor id='-1'/></link><width sOffset='0' a='2.78' b='-0.012' c='-0.00005' d='0'/></lane>"
       "<lane id='-2' type='driving'><width sOffset='0' a='0' b='0.05' c='0' d='0'/></lane></right></laneSection>"
       "</lanes></road>";
  return document(x.str());
}

/// The text of a shared map, or of a generated one ("grid_*", "every_feature"); empty when a shared map is absent.
std::string map_text(const std::string& name) {
  if (name == "every_feature") return every_feature_road();
  if (name.rfind("grid_", 0) != 0) return testing::read_shared("maps/opendrive/" + name + ".xodr");
  cooptraj::testing::XodrGridOptions o;
  if (name == "grid_4x4_curved") {
    o.rows = o.cols = 4;
  } else if (name == "grid_3x5_lht") {
    o.rows = 3;
    o.cols = 5;
    o.lht = true;
    o.curved = false;
  } else {
    o.rows = 2;
    o.cols = 6;
    o.lanes_per_direction = 3;
    o.lane_width_m = 3.25;
    o.block_m = 90;
  }
  return cooptraj::testing::make_xodr_grid(o);
}

std::string map_path(const std::string& name) {
  return std::string(COOPTRAJ_SHARED_DATA_DIR) + "/maps/opendrive/" + name + ".xodr";
}

/// Where a lanelet or line string came from (its opendrive:* tags).
struct Origin {
  std::string road;
  std::size_t section = 0;
  int lane = 0;
};

Origin origin_of(const AttributeList& attributes, const char* lane_key) {
  Origin o;
  o.road = attribute_or(attributes, "opendrive:road", "");
  o.section = static_cast<std::size_t>(std::stoul(attribute_or(attributes, "opendrive:section", "0")));
  o.lane = std::stoi(attribute_or(attributes, lane_key, "0"));
  return o;
}

double distance_to_polyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d ab = line[i + 1] - line[i];
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (line[i] + u * ab - p).norm());
  }
  if (line.size() == 1) best = (line[0] - p).norm();
  return best;
}

std::vector<Eigen::Vector2d> polyline(const LaneletMap& map, const LineString& line) {
  std::vector<Eigen::Vector2d> out;
  for (const std::size_t i : line.points) out.emplace_back(map.points[i].x_m, map.points[i].y_m);
  return out;
}

/// The analytic border sampled every `step` metres (and at both ends).
std::vector<Eigen::Vector2d> analytic_border(const ref::RefMap& m, const Origin& o, double step) {
  const ref::RefSection& section = m.road(o.road).sections.at(o.section);
  std::vector<Eigen::Vector2d> out;
  const int n = std::max(1, static_cast<int>(std::ceil((section.s1 - section.s0) / step)));
  for (int i = 0; i <= n; ++i) {
    const double s = section.s0 + (section.s1 - section.s0) * i / n;
    out.push_back(m.surface(o.road, s, m.border_t(o.road, o.section, o.lane, s)).head<2>());
  }
  return out;
}

/// Lanelets a and b share the two points of one end each (in any order): their
/// ends are joined. (Driving directions need not agree: CARLA's junction
/// sidewalks run against the sidewalks they continue.)
bool ends_joined(const LaneletMap& map, std::size_t a, std::size_t b) {
  const auto ends = [&](std::size_t i) {
    const Lanelet& l = map.lanelets[i];
    const auto point = [&](std::size_t line, bool inverted, bool end) {
      const auto& p = map.line_strings[line].points;
      return (end != inverted) ? p.back() : p.front();
    };
    return std::array<std::set<std::size_t>, 2>{
        std::set<std::size_t>{point(l.left, l.left_inverted, false), point(l.right, l.right_inverted, false)},
        std::set<std::size_t>{point(l.left, l.left_inverted, true), point(l.right, l.right_inverted, true)}};
  };
  const auto x = ends(a);
  const auto y = ends(b);
  return x[0] == y[0] || x[0] == y[1] || x[1] == y[0] || x[1] == y[1];
}

bool vehicle_lane(const std::string& type) {
  return odr::lanelet_subtype(type, "") == "road" || odr::lanelet_subtype(type, "") == "exit";
}

class RealOpenDrive : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    text_ = map_text(GetParam());
    if (text_.empty()) GTEST_SKIP() << "shared data absent: " << map_path(GetParam());
    reference_ = ref::RefMap::load_text(text_);
    odr::LoadOptions options;
    options.source_name = GetParam();
    loaded_ = odr::load_opendrive(text_, options);
    for (std::size_t i = 0; i < loaded_.map.lanelets.size(); ++i) {
      const Origin o = origin_of(loaded_.map.lanelets[i].attributes, "opendrive:lane");
      lanelet_of_[{o.road, o.section, o.lane}] = i;
    }
  }

  std::string text_;
  ref::RefMap reference_;
  odr::LoadResult loaded_;
  std::map<std::tuple<std::string, std::size_t, int>, std::size_t> lanelet_of_;
};

TEST_P(RealOpenDrive, LaneBordersLieWithinTheChordToleranceOfTheAnalyticGeometry) {
  const double tolerance = odr::LaneletBuildOptions{}.chord_tolerance_m + 1e-3;  // + joined ends (< 1 mm here)
  double worst_sample = 0, worst_vertex = 0;
  std::size_t borders = 0, vertices = 0;
  for (const LineString& line : loaded_.map.line_strings) {
    const Origin o = origin_of(line.attributes, "opendrive:border");
    const std::vector<Eigen::Vector2d> bound = polyline(loaded_.map, line);
    const std::vector<Eigen::Vector2d> fine = analytic_border(reference_, o, 0.01);
    // Every analytic sample close to the bound, and every bound vertex on the curve.
    for (const Eigen::Vector2d& p : analytic_border(reference_, o, 0.25)) {
      worst_sample = std::max(worst_sample, distance_to_polyline(p, bound));
    }
    for (const Eigen::Vector2d& v : bound) worst_vertex = std::max(worst_vertex, distance_to_polyline(v, fine));
    ++borders;
    vertices += bound.size();
  }
  std::cout << GetParam() << ": " << borders << " borders, " << vertices << " vertices; worst analytic sample "
            << worst_sample * 1000 << " mm from its bound, worst vertex " << worst_vertex * 1000
            << " mm from the curve\n";
  EXPECT_GT(borders, 0u);
  EXPECT_LE(worst_sample, tolerance);
  EXPECT_LE(worst_vertex, tolerance);
}

TEST_P(RealOpenDrive, EveryDeclaredLaneLinkIsALaneletSuccessorUnlessALaneOpensThere) {
  const WorldModel model(loaded_.map);
  std::size_t linked = 0, successors = 0, openings = 0, road_links = 0;
  for (const ref::RefLink& link : reference_.links()) {
    const auto a = lanelet_of_.find({link.road_a, link.section_a, link.lane_a});
    const auto b = lanelet_of_.find({link.road_b, link.section_b, link.lane_b});
    if (a == lanelet_of_.end() || b == lanelet_of_.end()) continue;  // a zero-width lane has no lanelet
    ++linked;
    // The world model's topology covers road lanelets; every lanelet shares its end points.
    bool joined = ends_joined(loaded_.map, a->second, b->second);
    if (model.is_road(a->second) && model.is_road(b->second)) {
      const auto& succ_a = model.successors(a->second);
      const auto& succ_b = model.successors(b->second);
      joined = std::count(succ_a.begin(), succ_a.end(), b->second) > 0 ||
               std::count(succ_b.begin(), succ_b.end(), a->second) > 0;
      road_links += joined ? 1 : 0;
    }
    if (joined) {
      ++successors;
      continue;
    }
    // A lane that opens from or closes to zero width meets its link at one border only.
    const auto width_at = [&](const std::string& road, std::size_t section, int lane, bool at_end) {
      const ref::RefSection& s = reference_.road(road).sections.at(section);
      const double at = at_end ? s.s1 : s.s0;
      const int inner = lane > 0 ? lane - 1 : lane + 1;
      return std::abs(reference_.border_t(road, section, lane, at) - reference_.border_t(road, section, inner, at));
    };
    const double wa = width_at(link.road_a, link.section_a, link.lane_a, link.at_end_a);
    const double wb = width_at(link.road_b, link.section_b, link.lane_b, link.at_end_b);
    if (std::abs(wa - wb) > 0.5) {
      ++openings;
      continue;
    }
    ADD_FAILURE() << GetParam() << ": road " << link.road_a << " section " << link.section_a << " lane " << link.lane_a
                  << " -> road " << link.road_b << " section " << link.section_b << " lane " << link.lane_b
                  << " is not a successor";
  }
  std::cout << GetParam() << ": " << reference_.links().size() << " declared lane links, " << linked
            << " between lanelets, " << successors << " successors (" << road_links << " of road lanelets in the world model), "
            << openings << " lane openings\n";
  EXPECT_EQ(loaded_.build.links_missing_target, 0u);
}

TEST_P(RealOpenDrive, LaneIdsAndCountsFollowTheFilesVehicleLanes) {
  const WorldModel model(loaded_.map);
  std::size_t checked = 0;
  for (const ref::RefRoad& road : reference_.roads()) {
    for (std::size_t k = 0; k < road.sections.size(); ++k) {
      for (const int sign : {-1, +1}) {
        // Vehicle lanes on one side, inner to outer, while they are contiguous from the centre.
        std::vector<int> ids;
        for (int id = sign;; id += sign) {
          const auto it = std::find_if(road.sections[k].lanes.begin(), road.sections[k].lanes.end(),
                                       [&](const ref::RefLane& l) { return l.id == id; });
          if (it == road.sections[k].lanes.end()) break;
          if (vehicle_lane(it->type) && lanelet_of_.count({road.id, k, id}) > 0) ids.push_back(id);
        }
        for (std::size_t i = 0; i < ids.size(); ++i) {
          if (std::abs(ids[i]) != static_cast<int>(i) + 1) break;  // a non-vehicle lane nearer the centre
          const std::size_t index = lanelet_of_.at({road.id, k, ids[i]});
          std::size_t contiguous = 0;
          while (contiguous < ids.size() && std::abs(ids[contiguous]) == static_cast<int>(contiguous) + 1) ++contiguous;
          EXPECT_EQ(model.total_lanes(index), static_cast<int>(contiguous))
              << GetParam() << " road " << road.id << " section " << k << " lane " << ids[i];
          // Lane 1 is the leftmost in the driving direction: next to the centre
          // line in right-hand traffic, at the kerb in left-hand traffic.
          const int expected = road.lht ? static_cast<int>(contiguous - i) : static_cast<int>(i) + 1;
          EXPECT_EQ(model.lane_id(index), expected)
              << GetParam() << " road " << road.id << " section " << k << " lane " << ids[i];
          ++checked;
        }
      }
    }
  }
  std::cout << GetParam() << ": lane id and count checked on " << checked << " vehicle lanelets\n";
}

TEST_P(RealOpenDrive, PointsInsideALaneComeBackWithItsLaneletAndOffRoadOutsideVehicleLanes) {
  const WorldModel model(loaded_.map);
  const double margin = model.config().on_road_margin_m;
  std::size_t vehicle_points = 0, other_points = 0;
  for (const auto& [key, index] : lanelet_of_) {
    const auto& [road_id, k, lane] = key;
    const ref::RefRoad& road = reference_.road(road_id);
    const ref::RefSection& section = road.sections[k];
    const std::string type = std::find_if(section.lanes.begin(), section.lanes.end(), [&](const ref::RefLane& l) {
                               return l.id == lane;
                             })->type;
    const int inner = lane > 0 ? lane - 1 : lane + 1;
    for (const double f : {0.2, 0.5, 0.8}) {
      const double s = section.s0 + f * (section.s1 - section.s0);
      const double t_outer = reference_.border_t(road_id, k, lane, s);
      const double t_inner = reference_.border_t(road_id, k, inner, s);
      const double half_width = 0.5 * std::abs(t_outer - t_inner);
      if (half_width < 0.3) continue;  // too narrow to tell lanes apart by a point
      const Eigen::Vector3d p = reference_.surface(road_id, s, 0.5 * (t_outer + t_inner));
      // Driving direction: along s on the right in right-hand traffic.
      const double heading = reference_.reference(road_id, s).z() + ((lane < 0) != road.lht ? 0.0 : std::numbers::pi);
      const LaneQuery q = model.query(p.x(), p.y(), heading);
      if (vehicle_lane(type)) {
        ++vehicle_points;
        ASSERT_TRUE(q.inside) << GetParam() << " road " << road_id << " lane " << lane << " s " << s;
        if (road.junction == "-1") {
          EXPECT_EQ(q.lanelet_index, index) << GetParam() << " road " << road_id << " lane " << lane << " s " << s;
          EXPECT_EQ(q.lane_id, model.lane_id(index));
        } else {  // junction lanes overlap: any lanelet of the same junction
          EXPECT_EQ(attribute_or(loaded_.map.lanelets[q.lanelet_index].attributes, "opendrive:junction", ""),
                    road.junction);
        }
      } else {
        ++other_points;
        EXPECT_FALSE(q.inside) << GetParam() << " " << type << " road " << road_id << " lane " << lane << " s " << s;
        // Beyond the on-road margin of every vehicle lane, a sidewalk point is off the road.
        if (half_width > margin + 0.05 && road.junction == "-1") {
          EXPECT_FALSE(q.on_road) << GetParam() << " " << type << " road " << road_id << " lane " << lane;
        }
      }
    }
  }
  std::cout << GetParam() << ": " << vehicle_points << " points in vehicle lanes, " << other_points
            << " in other lanes\n";
}

TEST_P(RealOpenDrive, ConvertedOsmReadsBackWithTheSameLaneletsAndPositions) {
  odr::LoadOptions options;
  options.frame = geodesy::MapFrameConfig{geodesy::MapFrameConfig::Kind::kLocalEnu, {48.0, 11.0, 0.0}, 0, true};
  options.placement = odr::Placement::kOrigin;
  const odr::LoadResult placed = odr::load_opendrive(text_, options);
  std::ostringstream osm;
  write_osm(placed.map, osm, *placed.map.frame);
  OsmLoadOptions read;
  read.frame = options.frame;
  const OsmLoadResult back = load_osm(osm.str(), read);
  ASSERT_EQ(back.map.lanelets.size(), placed.map.lanelets.size());
  double worst = 0;
  for (std::size_t i = 0; i < placed.map.points.size(); ++i) {
    const MapPoint& a = placed.map.points[i];
    const MapPoint& b = back.map.points[*back.map.point_index(a.id)];
    worst = std::max(worst, std::hypot(a.x_m - loaded_.map.points[i].x_m, a.y_m - loaded_.map.points[i].y_m));
    worst = std::max(worst, std::hypot(a.x_m - b.x_m, a.y_m - b.y_m));
  }
  EXPECT_LT(worst, 1e-6) << "placement by origin keeps the inertial x/y; OSM keeps them to a micrometre";
  const WorldModel direct(loaded_.map);
  const WorldModel reread(back.map);
  for (std::size_t i = 0; i < placed.map.lanelets.size(); ++i) {
    const Lanelet& l = back.map.lanelets[*back.map.lanelet_index(placed.map.lanelets[i].id)];
    EXPECT_EQ(attribute_or(l.attributes, "type", ""), "lanelet");
    EXPECT_FALSE(attribute_or(l.attributes, "subtype", "").empty());
    EXPECT_EQ(direct.successors(i).size(),
              reread.successors(*back.map.lanelet_index(placed.map.lanelets[i].id)).size());
  }
}

TEST_P(RealOpenDrive, RoadSAndTComeBackAsTheFileDefinesThem) {
  odr::LoadOptions options;
  options.reference_lines = true;
  const odr::LoadResult r = odr::load_opendrive(text_, options);
  ASSERT_TRUE(r.reference_lines.has_value());
  double worst_s = 0, worst_t = 0;
  std::size_t points = 0;
  for (std::size_t i = 0; i < r.document.roads.size(); ++i) {
    const ref::RefRoad& road = reference_.road(r.document.roads[i].id);
    for (const double f : {0.1, 0.37, 0.5, 0.81}) {
      for (const double t : {-5.0, -1.5, 0.0, 2.5}) {
        const double s = f * road.length;
        // Only where the point is unambiguous: no closer approach of the line elsewhere.
        if (std::abs(t) > 2.0 && road.length < 20) continue;
        const Eigen::Vector3d ref_line = reference_.reference(road.id, s);
        const Eigen::Vector2d p = ref_line.head<2>() + t * Eigen::Vector2d(-std::sin(ref_line.z()), std::cos(ref_line.z()));
        const std::optional<odr::RoadCoordinates> st = r.reference_lines->locate(i, p.x(), p.y());
        ASSERT_TRUE(st.has_value());
        if (std::abs(st->t_m - t) > 0.5) continue;  // a sharp curve folds the offset line: another foot is closer
        worst_s = std::max(worst_s, std::abs(st->s_m - s));
        worst_t = std::max(worst_t, std::abs(st->t_m - t));
        ++points;
      }
    }
  }
  std::cout << GetParam() << ": road s/t of " << points << " points: worst s error " << worst_s * 1000
            << " mm, worst t error " << worst_t * 1000 << " mm\n";
  EXPECT_GT(points, 0u);
  EXPECT_LT(worst_s, 1e-3);
  EXPECT_LT(worst_t, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(SharedMaps, RealOpenDrive, ::testing::ValuesIn(kMaps),
                         [](const auto& p) { return p.param; });

TEST(OpenDrive, CarlaTownLoadsWithEveryJunctionConnection) {
  const std::string text = testing::read_shared("maps/opendrive/carla_Town01.xodr");
  if (text.empty()) GTEST_SKIP() << "shared data absent: " << map_path("carla_Town01");
  const odr::LoadResult r = odr::load_opendrive(text);
  EXPECT_EQ(r.document.roads.size(), 122u);
  EXPECT_EQ(r.document.junctions.size(), 12u);
  EXPECT_EQ(r.build.links, r.build.links_joined) << r.build.summary();
  EXPECT_EQ(r.build.links_apart, 0u);
  EXPECT_LT(r.build.max_join_gap_m, 1e-3);
  EXPECT_GT(r.parse.ignored.at("signals"), 0u);  // counted, not fatal
  // Town01's driving lanes are road, its sidewalks walkways, its shoulders not road.
  std::map<std::string, std::set<std::string>> subtypes;
  for (const Lanelet& l : r.map.lanelets) {
    subtypes[attribute_or(l.attributes, "opendrive:lane_type", "")].insert(attribute_or(l.attributes, "subtype", ""));
  }
  EXPECT_EQ(subtypes["driving"], std::set<std::string>{"road"});
  EXPECT_EQ(subtypes["sidewalk"], std::set<std::string>{"walkway"});
  EXPECT_EQ(subtypes["shoulder"], std::set<std::string>{"shoulder"});
}

TEST(OpenDrive, GeoReferencePlacesTheMapThroughProj) {
  const std::string text = testing::read_shared("maps/opendrive/carla_Town01.xodr");
  if (text.empty()) GTEST_SKIP() << "shared data absent: " << map_path("carla_Town01");
  // Town01's geoReference is a transverse Mercator at 0 N 0 E with scale 1: near
  // its origin a local ENU frame there agrees with the inertial plane to ~1e-6 m.
  odr::LoadOptions options;
  options.frame = geodesy::MapFrameConfig{geodesy::MapFrameConfig::Kind::kLocalEnu, {0.0, 0.0, 0.0}, 0, true};
  options.placement = odr::Placement::kGeoReference;
  const odr::LoadResult placed = odr::load_opendrive(text, options);
  const odr::LoadResult inertial = odr::load_opendrive(text);
  EXPECT_EQ(placed.placement_used, odr::Placement::kGeoReference);
  ASSERT_EQ(placed.map.points.size(), inertial.map.points.size());
  double worst = 0;
  for (std::size_t i = 0; i < placed.map.points.size(); ++i) {
    worst = std::max(worst, std::hypot(placed.map.points[i].x_m - inertial.map.points[i].x_m,
                                       placed.map.points[i].y_m - inertial.map.points[i].y_m));
  }
  EXPECT_LT(worst, 1e-3);
  // The same file placed in a UTM frame 33 degrees of longitude away cannot be placed: one clear error.
  options.frame = geodesy::MapFrameConfig{geodesy::MapFrameConfig::Kind::kUtm, {48.0, 33.0, 0.0}, 0, true};
  EXPECT_THROW((void)odr::load_opendrive(text, options), ConfigError);
}

// ---- hand-written documents: rules and malformed input -------------------------------------------

/// A straight two-way road with a driving lane and a sidewalk on each side.
std::string straight_road(const std::string& id, double x0, const std::string& link = "",
                          const std::string& extra = "") {
  std::ostringstream r;
  r << "<road id='" << id << "' length='100' junction='-1'>" << link
    << "<type s='0' type='town'><speed max='50' unit='km/h'/></type>"
    << "<planView><geometry s='0' x='" << x0 << "' y='0' hdg='0' length='100'><line/></geometry></planView>"
    << "<lanes><laneSection s='0'>"
    << "<left><lane id='1' type='driving'><link><predecessor id='1'/><successor id='1'/></link>"
       "<width sOffset='0' a='3.5' b='0' c='0' d='0'/><roadMark sOffset='0' type='solid'/></lane>"
       "<lane id='2' type='sidewalk'><width sOffset='0' a='2' b='0' c='0' d='0'/></lane></left>"
    << "<center><lane id='0' type='none'><roadMark sOffset='0' type='broken'/></lane></center>"
    << "<right><lane id='-1' type='driving'><link><predecessor id='-1'/><successor id='-1'/></link>"
       "<width sOffset='0' a='3.5' b='0' c='0' d='0'/><roadMark sOffset='0' type='solid'/></lane>"
       "<lane id='-2' type='sidewalk'><width sOffset='0' a='2' b='0' c='0' d='0'/></lane></right>"
    << "</laneSection></lanes>" << extra << "</road>";
  return r.str();
}

TEST(OpenDrive, TwoLinkedRoadsShareLaneEndsAndDriveOnTheRight) {
  const std::string xml = document(
      straight_road("1", 0, "<link><successor elementType='road' elementId='2' contactPoint='start'/></link>") +
      straight_road("2", 100, "<link><predecessor elementType='road' elementId='1' contactPoint='end'/></link>"));
  const odr::LoadResult r = odr::load_opendrive(xml);
  ASSERT_EQ(r.map.lanelets.size(), 8u);
  EXPECT_EQ(r.build.links, 2u);
  EXPECT_EQ(r.build.links_joined, 2u);
  const WorldModel model(r.map);
  // Right lane of road 1 (id 3 in file order: left lanes first) drives +x into road 2's right lane.
  const LaneQuery east = model.query(50, -1.75, 0.0);
  const LaneQuery west = model.query(50, 1.75, std::numbers::pi);
  ASSERT_TRUE(east.inside);
  ASSERT_TRUE(west.inside);
  EXPECT_EQ(attribute_or(r.map.lanelets[east.lanelet_index].attributes, "opendrive:lane", ""), "-1");
  EXPECT_EQ(attribute_or(r.map.lanelets[west.lanelet_index].attributes, "opendrive:lane", ""), "1");
  ASSERT_EQ(model.successors(east.lanelet_index).size(), 1u);
  const Lanelet& next = r.map.lanelets[model.successors(east.lanelet_index)[0]];
  EXPECT_EQ(attribute_or(next.attributes, "opendrive:road", ""), "2");
  EXPECT_EQ(attribute_or(next.attributes, "opendrive:lane", ""), "-1");
  // Road 1's left lane drives -x: its successor is nothing (road 1 has no predecessor), road 2's left lane leads into
  // it.
  EXPECT_TRUE(model.successors(west.lanelet_index).empty());
  EXPECT_NEAR(east.s_m, 50.0, 1e-6);
  EXPECT_NEAR(east.d_m, 0.0, 1e-6);
  // Sidewalks are walkways and off the road; tags say where each lanelet came from.
  const LaneQuery walk = model.query(50, -4.5, 0.0);
  EXPECT_FALSE(walk.on_road);
  const Lanelet& l = r.map.lanelets[east.lanelet_index];
  EXPECT_EQ(attribute_or(l.attributes, "subtype", ""), "road");
  EXPECT_EQ(attribute_or(l.attributes, "location", ""), "urban");
  EXPECT_EQ(attribute_or(l.attributes, "speed_limit", ""), "50");
  EXPECT_EQ(attribute_or(l.attributes, "one_way", ""), "yes");
  // The centre line is broken (lane change allowed), the outer borders solid.
  const LineString& centre = r.map.line_strings[l.left];
  EXPECT_EQ(attribute_or(centre.attributes, "opendrive:border", ""), "0");
  EXPECT_EQ(attribute_or(centre.attributes, "subtype", ""), "dashed");
  EXPECT_EQ(attribute_or(r.map.line_strings[l.right].attributes, "subtype", ""), "solid");
}

TEST(OpenDrive, LeftHandTrafficSwapsTheDrivingDirections) {
  std::string road = straight_road("1", 0);
  road.replace(road.find("junction='-1'"), 13, "junction='-1' rule='LHT'");
  const odr::LoadResult r = odr::load_opendrive(document(road));
  const WorldModel model(r.map);
  const LaneQuery q = model.query(50, 1.75, 0.0);  // left of the reference line, driving +x
  ASSERT_TRUE(q.inside);
  EXPECT_EQ(attribute_or(r.map.lanelets[q.lanelet_index].attributes, "opendrive:lane", ""), "1");
  EXPECT_NEAR(std::remainder(q.lanelet_heading_rad, 2 * std::numbers::pi), 0.0, 1e-9);
}

TEST(OpenDrive, ArcRoadBoundsFollowTheCircleWithinTheTolerance) {
  // A quarter circle of radius 50 m; lane -1 from r = 50 to 53.5 m about (0, 50).
  const std::string xml = document(
      "<road id='7' length='78.53981633974483' junction='-1'><planView><geometry s='0' x='0' y='0' hdg='0' "
      "length='78.53981633974483'><arc curvature='0.02'/></geometry></planView><lanes><laneSection s='0'>"
      "<center><lane id='0' type='none'/></center><right><lane id='-1' type='driving'>"
      "<width sOffset='0' a='3.5' b='0' c='0' d='0'/></lane></right></laneSection></lanes></road>");
  for (const double tolerance : {0.02, 0.002}) {
    odr::LoadOptions options;
    options.lanelets.chord_tolerance_m = tolerance;
    const odr::LoadResult r = odr::load_opendrive(xml, options);
    ASSERT_EQ(r.map.lanelets.size(), 1u);
    const LaneletMap& m = r.map;
    for (const std::size_t line : {m.lanelets[0].left, m.lanelets[0].right}) {
      const double radius = attribute_or(m.line_strings[line].attributes, "opendrive:border", "") == "0" ? 50.0 : 53.5;
      const std::vector<Eigen::Vector2d> bound = polyline(m, m.line_strings[line]);
      double worst = 0;
      for (int i = 0; i <= 900; ++i) {
        const double a = std::numbers::pi / 2 * i / 900;
        worst = std::max(worst, distance_to_polyline({radius * std::sin(a), 50 - radius * std::cos(a)}, bound));
      }
      EXPECT_LE(worst, tolerance + 1e-9);
      EXPECT_GT(worst, tolerance / 10) << "no more points than the tolerance needs";
    }
  }
}

TEST(OpenDrive, TheSimulatorsFreewayWrittenAsOpenDriveGivesTheSameLanesAndFrenet) {
  // The simulator's analytic freeway (no ramp) as OpenDRIVE: its reference line
  // is the road's left edge, lanes -1..-n to the right; the Lanelet2 map the
  // simulator writes is the reference.
  sim::FreewaySpec spec;
  spec.on_ramp = false;
  spec.start_heading_rad = 0.3;
  spec.start_x_m = 12;
  spec.start_y_m = -40;
  const double arc_length = spec.curve_radius_m * spec.curve_angle_rad;
  const double length = spec.straight_in_m + arc_length + spec.straight_out_m;
  std::ostringstream x;
  x.precision(17);
  const sim::FreewayGeometry geo(spec);
  const sim::FreewayPose arc_start = geo.at(spec.straight_in_m, 0);
  const sim::FreewayPose out_start = geo.at(spec.straight_in_m + arc_length, 0);
  x << "<road id='1' length='" << length << "' junction='-1'><planView>"
    << "<geometry s='0' x='" << spec.start_x_m << "' y='" << spec.start_y_m << "' hdg='" << spec.start_heading_rad
    << "' length='" << spec.straight_in_m << "'><line/></geometry>"
    << "<geometry s='" << spec.straight_in_m << "' x='" << arc_start.x_m << "' y='" << arc_start.y_m << "' hdg='"
    << arc_start.heading_rad << "' length='" << arc_length << "'><arc curvature='" << 1.0 / spec.curve_radius_m
    << "'/></geometry>"
    << "<geometry s='" << spec.straight_in_m + arc_length << "' x='" << out_start.x_m << "' y='" << out_start.y_m
    << "' hdg='" << out_start.heading_rad << "' length='" << spec.straight_out_m << "'><line/></geometry>"
    << "</planView><lanes><laneSection s='0'><center><lane id='0' type='none'/></center><right>";
  for (int k = 1; k <= spec.lanes; ++k) {
    x << "<lane id='" << -k << "' type='driving'><width sOffset='0' a='" << spec.lane_width_m
      << "' b='0' c='0' d='0'/><roadMark sOffset='0' type='" << (k == spec.lanes ? "solid" : "broken") << "'/></lane>";
  }
  x << "</right></laneSection></lanes></road>";
  const odr::LoadResult xodr = odr::load_opendrive(document(x.str()));
  const WorldModel from_xodr(xodr.map);
  const WorldModel from_sim(sim::make_freeway_map(spec).map);

  double worst_s = 0, worst_d = 0;
  std::size_t points = 0;
  for (int lane = 1; lane <= spec.lanes; ++lane) {
    for (double u = 5; u < length - 5; u += 37.3) {
      for (const double side : {-1.2, 0.0, 0.9}) {
        const sim::FreewayPose p = geo.at(u, geo.lane_centre_offset_m(lane) + side);
        const LaneQuery a = from_xodr.query(p.x_m, p.y_m, p.heading_rad);
        const LaneQuery b = from_sim.query(p.x_m, p.y_m, p.heading_rad);
        ASSERT_TRUE(a.inside && b.inside) << "lane " << lane << " u " << u;
        EXPECT_EQ(a.lane_id, b.lane_id);
        EXPECT_EQ(a.total_lanes, b.total_lanes);
        worst_s = std::max(worst_s, std::abs(a.s_m - b.s_m));
        worst_d = std::max(worst_d, std::abs(a.d_m - b.d_m));
        ++points;
      }
    }
  }
  std::cout << "freeway as OpenDRIVE: " << points << " points, worst lane-chain s difference " << worst_s * 1000
            << " mm, worst d difference " << worst_d * 1000 << " mm\n";
  EXPECT_LT(worst_s, 0.02);
  EXPECT_LT(worst_d, 0.02);
  // The broken lines between lanes let vehicles change lanes; the solid edge does not.
  const LaneQuery middle = from_xodr.query(geo.at(100, geo.lane_centre_offset_m(2)).x_m,
                                           geo.at(100, geo.lane_centre_offset_m(2)).y_m);
  std::size_t lane_changes = 0;
  for (const RoutingEdge& e : from_xodr.routing_edges(middle.lanelet_index)) {
    lane_changes += e.kind != RoutingEdge::Kind::kSuccessor ? 1 : 0;
  }
  EXPECT_EQ(lane_changes, 2u);
}

TEST(OpenDrive, MalformedDocumentsGiveOneClearError) {
  const auto error_of = [](const std::string& xml) {
    try {
      odr::LoadOptions options;
      options.source_name = "bad.xodr";
      (void)odr::load_opendrive(xml, options);
    } catch (const MapError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("<OpenDRIVE><road").find("bad.xodr:1: not a readable XML document"), std::string::npos);
  EXPECT_NE(error_of("<osm/>").find("no <OpenDRIVE> root"), std::string::npos);
  EXPECT_NE(error_of(document("<road id='5' length='10'><lanes/></road>")).find("road 5: no <planView> geometry"),
            std::string::npos);
  EXPECT_NE(error_of(document("<road id='6' length='10'><planView><geometry s='0' x='nan' y='0' hdg='0' "
                              "length='10'><line/></geometry></planView></road>"))
                .find("road 6: <geometry> x='nan' is not a finite number"),
            std::string::npos);
  EXPECT_NE(error_of(document("<road id='8' length='10'><planView><geometry s='0' x='0' y='0' hdg='0' "
                              "length='10'><clothoid/></geometry></planView></road>"))
                .find("found <clothoid>"),
            std::string::npos);
  // Found by fuzz_opendrive: a spiral of 402 1/m over 30 m (12,000 rad of turn) took minutes to sample.
  EXPECT_NE(error_of(document("<road id='9' length='30'><planView><geometry s='0' x='0' y='0' hdg='0' "
                              "length='30'><spiral curvStart='0' curvEnd='402'/></geometry></planView></road>"))
                .find("road 9: <spiral> of 30.000000 m would turn the heading by 12060"),
            std::string::npos);
  EXPECT_NE(error_of(document("<road id='10' length='30'><planView><geometry s='0' x='0' y='0' hdg='0' "
                              "length='30'><arc curvature='-1e300'/></geometry></planView></road>"))
                .find("road 10: <arc> of 30.000000 m would turn"),
            std::string::npos);
}

TEST(OpenDrive, ATinyRecordOfHighCurvatureLoads) {
  // Converted maps hold millimetre records of high curvature: they turn little and are no error.
  std::string road = straight_road("1", 0);
  const std::string line = "<geometry s='0' x='0' y='0' hdg='0' length='100'><line/></geometry>";
  road.replace(road.find(line), line.size(),
               "<geometry s='0' x='0' y='0' hdg='0' length='99.999'><line/></geometry>"
               "<geometry s='99.999' x='99.999' y='0' hdg='0' length='0.001'><spiral curvStart='0' curvEnd='400'/>"
               "</geometry>");
  const odr::LoadResult loaded = odr::load_opendrive(document(road), odr::LoadOptions{});
  EXPECT_EQ(loaded.map.lanelets.size(), odr::load_opendrive(document(straight_road("1", 0))).map.lanelets.size());
  EXPECT_EQ(loaded.build.lanes_unusable, 0u);
}

TEST(OpenDrive, UnusableElementsAreCountedAndTheRestLoads) {
  const std::string xml = document(
      straight_road("1", 0, "<link><successor elementType='road' elementId='99' contactPoint='start'/></link>",
                    "<objects><object id='1'/></objects><signals/><surface/>") +
      "<controller id='1'/><road id='2' length='10'><planView><geometry s='0' x='0' y='50' hdg='0' length='10'>"
      "<line/></geometry></planView><lanes><laneSection s='0'><right><lane id='-1' type='driving'>"
      "<width sOffset='0' a='abc' b='0' c='0' d='0'/></lane><lane id='-3' type='driving'/></right>"
      "</laneSection></lanes></road>");
  const odr::LoadResult r = odr::load_opendrive(xml);
  EXPECT_EQ(r.document.roads.size(), 2u);
  EXPECT_EQ(r.parse.ignored.at("objects"), 1u);
  EXPECT_EQ(r.parse.ignored.at("controller"), 1u);
  EXPECT_EQ(r.build.links_missing_target, 2u) << r.build.summary();  // both lanes of road 1 name road 99
  EXPECT_GE(r.parse.warning_count, 2u);                              // width 'abc', lane -3 without -2
  EXPECT_NE(r.summary().find("ignored: "), std::string::npos);
  EXPECT_EQ(r.map.lanelets.size(), 4u) << "road 2's only lane has width 0 ('abc' read as 0): no lanelet";
}

TEST(OpenDrive, ASuperelevationOrLaneWidthNoRoadHasIsReadAsZeroWithAWarning) {
  // Found by fuzz_opendrive: a cubic term of 2 rolled the road through thousands of turns, and every
  // lane border took 20,000 points.
  const std::string rolled = straight_road(
      "1", 0, "", "<lateralProfile><superelevation s='0' a='0.02' b='0' c='0' d='2'/></lateralProfile>");
  const std::string banked = straight_road(
      "1", 0, "", "<lateralProfile><superelevation s='0' a='0.1' b='0' c='0' d='0'/></lateralProfile>");
  const odr::LoadResult r = odr::load_opendrive(document(rolled));
  ASSERT_EQ(r.document.roads.size(), 1u);
  EXPECT_EQ(r.document.roads[0].superelevation.at(0).d, 0.0);
  EXPECT_EQ(r.parse.warning_count, 1u);
  EXPECT_NE(r.parse.warnings.at(0).find("road 1: superelevation at s=0.000000 reaches 2000000.02"), std::string::npos)
      << r.parse.warnings.at(0);
  EXPECT_EQ(r.map.lanelets.size(), odr::load_opendrive(document(straight_road("1", 0))).map.lanelets.size());
  // Found by fuzz_opendrive likewise: a width cubic of 5 made a lane 7.8 km wide.
  std::string wide = straight_road("1", 0);
  const std::string width = "<lane id='-1' type='driving'><link><predecessor id='-1'/><successor id='-1'/></link>"
                            "<width sOffset='0' a='3.5' b='0' c='0' d='0'/>";
  ASSERT_NE(wide.find(width), std::string::npos);
  wide.replace(wide.find(width), width.size(),
               "<lane id='-1' type='driving'><link><predecessor id='-1'/><successor id='-1'/></link>"
               "<width sOffset='0' a='3.5' b='0' c='0' d='5'/>");
  const odr::LoadResult w = odr::load_opendrive(document(wide));
  EXPECT_EQ(w.parse.warning_count, 1u);
  EXPECT_NE(w.parse.warnings.at(0).find("road 1 lane -1: width at s=0.000000 grows past 100 m; read as 0"),
            std::string::npos)
      << w.parse.warnings.at(0);
  const odr::LoadResult b = odr::load_opendrive(document(banked));
  EXPECT_EQ(b.document.roads[0].superelevation.at(0).a, 0.1) << "a 6 deg bank is a road's";
  EXPECT_EQ(b.parse.warning_count, 0u);
}

TEST(OpenDrive, MapFileRefusesAFolderAndAMapWithoutLanelets) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cooptraj_map_file_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  try {
    (void)load_map_file(dir);
    ADD_FAILURE() << "a folder loaded as a map";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("'" + dir.string() + "' is a folder"), std::string::npos) << e.what();
  }
  const std::filesystem::path empty = dir / "empty.osm";
  std::ofstream(empty) << "<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6'>\n"
                          "<node id='1' lat='49.0' lon='8.4'/>\n</osm>\n";
  try {
    (void)load_map_file(empty);
    ADD_FAILURE() << "a map without lanelets loaded";
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find(empty.string() + " holds no lanelets"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(OpenDrive, MapFilePicksTheFormatByExtension) {
  EXPECT_EQ(map_format_of("a/b/Town10HD.XODR"), MapFormat::kOpenDrive);
  EXPECT_EQ(map_format_of("a/b/map.osm"), MapFormat::kLanelet2Osm);
  EXPECT_THROW((void)load_map_file("/nonexistent/dir/map.xodr"), IoError);
  if (testing::read_shared("maps/opendrive/soderleden.xodr").empty()) {
    GTEST_SKIP() << "shared data absent: " << map_path("soderleden");
  }
  const MapFile f = load_map_file(map_path("soderleden"));
  EXPECT_EQ(f.format, MapFormat::kOpenDrive);
  EXPECT_TRUE(f.opendrive.has_value());
  EXPECT_NE(f.summary.find("OpenDRIVE"), std::string::npos);
  EXPECT_FALSE(f.warnings.empty()) << "soderleden's merging lane -3 is reported";
}

}  // namespace
}  // namespace cooptraj::worldmodel
