// Independent reference reader for ASAM OpenDRIVE (.xodr) files, used only by tests.
//
// It is deliberately written without looking at the production reader in
// common/worldmodel so that tests can compare the two. It favours plain code and
// accuracy over speed: clothoids and poly3 arc lengths are integrated numerically
// with composite Gauss-Legendre quadrature on every query.
//
// Conventions (OpenDRIVE 1.4-1.8):
//  * s is clamped to [0, road length] in every query.
//  * For geometry records the record with the largest start <= s applies (the
//    first record if none); a query past a record's end extrapolates that record.
//  * Cubic profiles (elevation, superelevation, laneOffset, lane width, lane border)
//    use the last record with start <= s, and are 0 when there is none.
//  * The header <offset> element and lateral <shape>/<crossfall> are ignored.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

namespace pugi {
class xml_node;
}

namespace cooptraj::test::xodr {

/// One lane of a lane section (the centre lane is never listed).
struct RefLane {
  int id;            ///< OpenDRIVE lane id, > 0 left of the centre lane, < 0 right.
  std::string type;  ///< The lane's type attribute ("driving", "sidewalk", ...).
};

/// One lane section of a road, spanning [s0, s1).
struct RefSection {
  double s0, s1;               ///< Start and end s; the last section ends at the road length.
  std::vector<RefLane> lanes;  ///< All lanes except the centre lane, in file order.
};

namespace detail {

/// Cubic a + b*ds + c*ds^2 + d*ds^3 starting at s (or sOffset for lane records).
struct Cubic {
  double s, a, b, c, d;
  double operator()(double ds) const { return a + ds * (b + ds * (c + ds * d)); }
};

/// One planView <geometry> record.
struct Geometry {
  enum class Kind { Line, Arc, Spiral, Poly3, ParamPoly3 };
  double s = 0, x = 0, y = 0, hdg = 0, length = 0;
  Kind kind = Kind::Line;
  double k0 = 0, k1 = 0;                  ///< arc: k0; spiral: curvStart, curvEnd.
  double a = 0, b = 0, c = 0, d = 0;      ///< poly3 coefficients.
  double au = 0, bu = 0, cu = 0, du = 0;  ///< paramPoly3 u coefficients.
  double av = 0, bv = 0, cv = 0, dv = 0;  ///< paramPoly3 v coefficients.
  bool normalized = true;                 ///< paramPoly3 pRange == "normalized".
};

/// Evaluates a geometry record at ds (distance from its start): inertial x, y, heading.
Eigen::Vector3d eval_geometry(const Geometry& g, double ds);

/// Private per-lane data, parallel to RefSection::lanes.
struct LaneData {
  std::vector<Cubic> width;                   ///< <width> records (s = sOffset).
  std::vector<Cubic> border;                  ///< <border> records (s = sOffset).
  std::vector<int> predecessors, successors;  ///< lane <link> ids.
};

/// A road-level <predecessor>/<successor> link.
struct RoadLink {
  std::string type;     ///< "road" or "junction"; empty when absent.
  std::string id;       ///< elementId.
  std::string contact;  ///< contactPoint ("start"/"end"), may be empty.
};

}  // namespace detail

/// One road with its lane sections plus the private data needed for evaluation.
struct RefRoad {
  std::string id;
  std::string junction;  ///< The junction attribute ("-1" for ordinary roads).
  double length;
  bool lht;  ///< rule="LHT".
  std::vector<RefSection> sections;

  // Private data (read by RefMap; tests may inspect geometry directly).
  std::vector<detail::Geometry> geometry;                             ///< Sorted by s (stable).
  std::vector<detail::Cubic> elevation, superelevation, lane_offset;  ///< Sorted by s.
  std::vector<std::vector<detail::LaneData>> lane_data;               ///< [section][lane], parallel to sections.
  detail::RoadLink predecessor, successor;
};

/// A declared lane-level connection: the end of lane_a (its section's s1 when
/// at_end_a, else s0) meets the end of lane_b (likewise). Each physical connection
/// appears once (A-B and B-A are the same).
struct RefLink {
  std::string road_a;
  std::size_t section_a;
  int lane_a;
  bool at_end_a;
  std::string road_b;
  std::size_t section_b;
  int lane_b;
  bool at_end_b;
};

/// A loaded OpenDRIVE map.
class RefMap {
 public:
  /// Loads an .xodr file; throws std::runtime_error on failure.
  static RefMap load(const std::string& path);
  /// Loads OpenDRIVE XML from a string; throws std::runtime_error on failure.
  static RefMap load_text(const std::string& xml);

  /// All roads in file order.
  const std::vector<RefRoad>& roads() const { return roads_; }
  /// The road with the given id; throws std::out_of_range if absent.
  const RefRoad& road(const std::string& id) const;

  /// Reference line at s: x, y, heading.
  Eigen::Vector3d reference(const std::string& road, double s) const;
  /// t of the OUTER border of lane_id in section at s (lane 0 = centre lane =
  /// laneOffset(s)). Throws std::out_of_range for an unknown section or lane.
  double border_t(const std::string& road, std::size_t section, int lane_id, double s) const;
  /// Inertial x, y, z of (s, t): ref(s) + t*cos(sup)*leftNormal(s),
  /// z = elevation(s) + t*sin(sup).
  Eigen::Vector3d surface(const std::string& road, double s, double t) const;
  /// All declared lane links (within roads, road-road and junction laneLinks).
  const std::vector<RefLink>& links() const { return links_; }

 private:
  static RefMap from_xml(const pugi::xml_node& root);  // root = <OpenDRIVE>
  void build_links(const pugi::xml_node& root);
  void add_link(const RefLink& link);
  bool has_lane(const std::string& road, std::size_t section, int lane) const;

  std::vector<RefRoad> roads_;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<RefLink> links_;
};

}  // namespace cooptraj::test::xodr
