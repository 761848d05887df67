// Self-checks of the independent OpenDRIVE reference reader (xodr_reference.hpp)
// on hand-written .xodr text, plus continuity checks on the real files in
// ../shared/data/maps/opendrive (skipped visibly when absent).
#include "xodr_reference.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace cooptraj::test::xodr {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

/// Writes an OpenDRIVE document around body to a temp file and loads it with
/// RefMap::load (also checks load_text agrees on the road count).
RefMap load_xml(const std::string& body) {
  const std::string xml =
      "<?xml version=\"1.0\"?>\n<OpenDRIVE>\n<header revMajor=\"1\" revMinor=\"6\"/>\n" + body + "\n</OpenDRIVE>\n";
  static int counter = 0;
  const fs::path path = fs::temp_directory_path() /
                        ("xodr_ref_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".xodr");
  {
    std::ofstream out(path);
    out << xml;
  }
  RefMap map = RefMap::load(path.string());
  fs::remove(path);
  EXPECT_EQ(RefMap::load_text(xml).roads().size(), map.roads().size());
  return map;
}

/// A road with one geometry record (child element text) and one plain lane section.
std::string road(const std::string& id, double length, const std::string& geometry_attrs, const std::string& child,
                 const std::string& extra = "") {
  std::ostringstream o;
  o.precision(17);
  o << "<road id=\"" << id << "\" junction=\"-1\" length=\"" << length << "\">\n"
    << "<planView><geometry s=\"0\" " << geometry_attrs << " length=\"" << length << "\">" << child
    << "</geometry></planView>\n"
    << extra << "<lanes><laneSection s=\"0\"><center><lane id=\"0\" type=\"none\"/></center><right>"
    << "<lane id=\"-1\" type=\"driving\"><width sOffset=\"0\" a=\"3.5\" b=\"0\" c=\"0\" d=\"0\"/></lane>"
    << "</right></laneSection></lanes>\n</road>\n";
  return o.str();
}

void expect_near3(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

TEST(XodrReference, LoadFailureThrows) {
  EXPECT_THROW(RefMap::load("/nonexistent/dir/none.xodr"), std::runtime_error);
  EXPECT_THROW(RefMap::load_text("<OpenDRIVE><road"), std::runtime_error);
  EXPECT_THROW(RefMap::load_text("<notOpenDRIVE/>"), std::runtime_error);
}

TEST(XodrReference, Line) {
  const RefMap m = load_xml(road("7", 10, "x=\"1\" y=\"2\" hdg=\"0.5\"", "<line/>"));
  ASSERT_EQ(m.roads().size(), 1u);
  const RefRoad& r = m.road("7");
  EXPECT_EQ(r.junction, "-1");
  EXPECT_FALSE(r.lht);
  ASSERT_EQ(r.sections.size(), 1u);
  EXPECT_DOUBLE_EQ(r.sections[0].s1, 10.0);
  expect_near3(m.reference("7", 4), {1 + 4 * std::cos(0.5), 2 + 4 * std::sin(0.5), 0.5}, 1e-12);
  // Clamped to the road length.
  expect_near3(m.reference("7", 25), m.reference("7", 10), 1e-12);
  EXPECT_THROW(m.road("nope"), std::out_of_range);
}

TEST(XodrReference, ArcOfKnownRadius) {
  const double radius = 20.0;
  const double len = kPi * radius / 2;  // quarter circle, left turn
  const RefMap m = load_xml(road("a", len, "x=\"0\" y=\"0\" hdg=\"0\"", "<arc curvature=\"0.05\"/>") +
                            road("b", len, "x=\"5\" y=\"5\" hdg=\"1\"", "<arc curvature=\"-0.05\"/>"));
  expect_near3(m.reference("a", len), {radius, radius, kPi / 2}, 1e-9);
  expect_near3(m.reference("a", len / 2), {radius * std::sin(kPi / 4), radius * (1 - std::cos(kPi / 4)), kPi / 4},
               1e-9);
  // Right turn: centre lies to the right of the start heading.
  const Eigen::Vector2d centre(5 + radius * std::sin(1.0), 5 - radius * std::cos(1.0));
  const Eigen::Vector3d end = m.reference("b", len);
  EXPECT_NEAR((end.head<2>() - centre).norm(), radius, 1e-9);
  EXPECT_NEAR(end.z(), 1 - kPi / 2, 1e-12);
}

/// Clothoid from zero curvature by its Taylor (Fresnel) series:
/// x = sum (-1)^n a^(2n) s^(4n+1) / ((2n)! (4n+1)), y = sum (-1)^n a^(2n+1) s^(4n+3) / ((2n+1)! (4n+3)),
/// with heading a*s^2, a = k1 / (2 L).
Eigen::Vector2d clothoid_series(double a, double s) {
  double x = 0, y = 0;
  double fact = 1;  // m!
  for (int m = 0; m < 60; ++m) {
    if (m > 0) fact *= m;
    const double term = std::pow(a, m) * std::pow(s, 2 * m + 1) / (fact * (2 * m + 1));
    const double sign = (m / 2) % 2 == 0 ? 1.0 : -1.0;
    (m % 2 == 0 ? x : y) += sign * term;
  }
  return {x, y};
}

TEST(XodrReference, SpiralFromZeroCurvature) {
  const double len = 100, k1 = 0.05, hdg = 0.4, x0 = 3, y0 = -2;
  const RefMap m =
      load_xml(road("s", len, "x=\"3\" y=\"-2\" hdg=\"0.4\"", "<spiral curvStart=\"0\" curvEnd=\"0.05\"/>"));
  const double a = k1 / (2 * len);
  for (const double s : {0.0, 10.0, 37.5, 80.0, 100.0}) {
    const Eigen::Vector2d local = clothoid_series(a, s);
    const Eigen::Vector3d p = m.reference("s", s);
    EXPECT_NEAR(p.x(), x0 + std::cos(hdg) * local.x() - std::sin(hdg) * local.y(), 1e-7) << s;
    EXPECT_NEAR(p.y(), y0 + std::sin(hdg) * local.x() + std::cos(hdg) * local.y(), 1e-7) << s;
    EXPECT_NEAR(p.z(), hdg + a * s * s, 1e-12) << s;
  }
}

TEST(XodrReference, SpiralGeneralAndConstantCurvature) {
  const double len = 80, k0 = 0.02, k1 = -0.03;
  const RefMap m =
      load_xml(road("g", len, "x=\"0\" y=\"0\" hdg=\"-0.2\"", "<spiral curvStart=\"0.02\" curvEnd=\"-0.03\"/>") +
               road("c", len, "x=\"0\" y=\"0\" hdg=\"-0.2\"", "<spiral curvStart=\"0.04\" curvEnd=\"0.04\"/>") +
               road("arc", len, "x=\"0\" y=\"0\" hdg=\"-0.2\"", "<arc curvature=\"0.04\"/>"));
  // Composite Simpson with many steps, a different method from the reader's.
  const int n = 200000;
  const double h = len / n;
  auto th = [&](double u) { return -0.2 + k0 * u + (k1 - k0) / (2 * len) * u * u; };
  double x = 0, y = 0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    x += w * std::cos(th(i * h));
    y += w * std::sin(th(i * h));
  }
  expect_near3(m.reference("g", len), {x * h / 3, y * h / 3, th(len)}, 1e-8);
  for (const double s : {5.0, 40.0, 80.0}) expect_near3(m.reference("c", s), m.reference("arc", s), 1e-8);
}

TEST(XodrReference, Poly3ParabolaUsesArcLength) {
  // v(u) = c u^2 with arc length S(u) = u/2 sqrt(1+4c^2u^2) + asinh(2cu)/(4c).
  const double c = 0.01, u = 30, hdg = 0.3;
  const double S = u / 2 * std::sqrt(1 + 4 * c * c * u * u) + std::asinh(2 * c * u) / (4 * c);
  const RefMap m = load_xml(road("p", S, "x=\"1\" y=\"1\" hdg=\"0.3\"", "<poly3 a=\"0\" b=\"0\" c=\"0.01\" d=\"0\"/>") +
                            road("q", 40, "x=\"1\" y=\"1\" hdg=\"0.3\"", "<poly3 a=\"0\" b=\"0\" c=\"0\" d=\"0\"/>"));
  const double v = c * u * u;
  expect_near3(m.reference("p", S),
               {1 + std::cos(hdg) * u - std::sin(hdg) * v, 1 + std::sin(hdg) * u + std::cos(hdg) * v,
                hdg + std::atan(2 * c * u)},
               1e-8);
  expect_near3(m.reference("q", 25), {1 + 25 * std::cos(hdg), 1 + 25 * std::sin(hdg), hdg}, 1e-10);
}

TEST(XodrReference, ParamPoly3BothRanges) {
  const double len = 50;
  const RefMap m =
      load_xml(road("n", len, "x=\"2\" y=\"3\" hdg=\"0.3\"",
                    "<paramPoly3 aU=\"0\" bU=\"50\" cU=\"0\" dU=\"0\" aV=\"0\" bV=\"0\" cV=\"0\" dV=\"0\"/>") +
               road("l", len, "x=\"2\" y=\"3\" hdg=\"0.3\"",
                    "<paramPoly3 aU=\"0\" bU=\"1\" cU=\"0\" dU=\"0\" aV=\"0\" bV=\"0\" cV=\"0\" dV=\"0\" "
                    "pRange=\"arcLength\"/>") +
               // The same cubic curve in both parameterisations (arcLength coefficients scaled by L^-k).
               road("cn", len, "x=\"0\" y=\"0\" hdg=\"1\"",
                    "<paramPoly3 aU=\"0\" bU=\"40\" cU=\"5\" dU=\"-2\" aV=\"0\" bV=\"3\" cV=\"10\" dV=\"-4\" "
                    "pRange=\"normalized\"/>") +
               road("cl", len, "x=\"0\" y=\"0\" hdg=\"1\"",
                    "<paramPoly3 aU=\"0\" bU=\"0.8\" cU=\"0.002\" dU=\"-0.000016\" aV=\"0\" bV=\"0.06\" cV=\"0.004\" "
                    "dV=\"-0.000032\" pRange=\"arcLength\"/>"));
  for (const double s : {0.0, 12.5, 33.0, 50.0}) {
    const Eigen::Vector3d expect(2 + s * std::cos(0.3), 3 + s * std::sin(0.3), 0.3);
    expect_near3(m.reference("n", s), expect, 1e-10);
    expect_near3(m.reference("l", s), expect, 1e-10);
    expect_near3(m.reference("cn", s), m.reference("cl", s), 1e-9);
  }
  // End of the curved one: p = 1 -> (u, v) = (43, 9), heading 1 + atan2(3+20-12, 40+10-6).
  const double c1 = std::cos(1.0), s1 = std::sin(1.0);
  expect_near3(m.reference("cn", len), {c1 * 43 - s1 * 9, s1 * 43 + c1 * 9, 1 + std::atan2(11.0, 44.0)}, 1e-10);
}

/// Straight road along x with two lane sections: width chains, laneOffset records,
/// width sOffset, a border-only lane and a lane with both width and border.
const char* kLaneRoad = R"(
<road id="L" junction="-1" length="100">
  <planView><geometry s="0" x="0" y="0" hdg="0" length="100"><line/></geometry></planView>
  <lanes>
    <laneOffset s="0" a="0.5" b="0.01" c="0" d="0"/>
    <laneOffset s="50" a="1.0" b="0" c="0" d="0"/>
    <laneSection s="0">
      <left>
        <lane id="2" type="sidewalk">
          <width sOffset="0" a="2" b="0" c="0" d="0"/>
          <width sOffset="10" a="2" b="0.1" c="0" d="0"/>
        </lane>
        <lane id="1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane>
      </left>
      <center><lane id="0" type="none"/></center>
      <right><lane id="-1" type="driving"><width sOffset="0" a="3.5" b="-0.01" c="0" d="0"/></lane></right>
    </laneSection>
    <laneSection s="60">
      <center><lane id="0" type="none"/></center>
      <right>
        <lane id="-1" type="driving">
          <width sOffset="0" a="3" b="0" c="0" d="0"/>
          <border sOffset="0" a="-20" b="0" c="0" d="0"/>
        </lane>
        <lane id="-2" type="shoulder"><border sOffset="0" a="-8" b="0.02" c="0.001" d="0"/></lane>
        <lane id="-3" type="border"><width sOffset="0" a="1" b="0" c="0" d="0"/></lane>
      </right>
    </laneSection>
  </lanes>
</road>)";

TEST(XodrReference, LaneWidthsOffsetsAndBorders) {
  const RefMap m = load_xml(kLaneRoad);
  const RefRoad& r = m.road("L");
  ASSERT_EQ(r.sections.size(), 2u);
  EXPECT_DOUBLE_EQ(r.sections[0].s0, 0);
  EXPECT_DOUBLE_EQ(r.sections[0].s1, 60);
  EXPECT_DOUBLE_EQ(r.sections[1].s1, 100);
  EXPECT_EQ(r.sections[0].lanes.size(), 3u);
  EXPECT_EQ(r.sections[1].lanes.size(), 3u);
  for (const RefLane& l : r.sections[1].lanes) {
    if (l.id == -2) {
      EXPECT_EQ(l.type, "shoulder");
    }
  }
  // Section 0 at s = 20: offset 0.7; lane 1 +3; lane 2 +(2 + 0.1*10); lane -1 -(3.5 - 0.2).
  EXPECT_NEAR(m.border_t("L", 0, 0, 20), 0.7, 1e-12);
  EXPECT_NEAR(m.border_t("L", 0, 1, 20), 3.7, 1e-12);
  EXPECT_NEAR(m.border_t("L", 0, 2, 20), 6.7, 1e-12);
  EXPECT_NEAR(m.border_t("L", 0, 2, 5), 0.55 + 3 + 2, 1e-12);
  EXPECT_NEAR(m.border_t("L", 0, -1, 20), 0.7 - 3.3, 1e-12);
  // Section 1 at s = 70: offset 1.0; lane -1 width wins over its border; lane -2 border only.
  EXPECT_NEAR(m.border_t("L", 1, -1, 70), -2.0, 1e-12);
  EXPECT_NEAR(m.border_t("L", 1, -2, 70), -8 + 0.2 + 0.1, 1e-12);
  EXPECT_NEAR(m.border_t("L", 1, -3, 70), -8 + 0.2 + 0.1 - 1, 1e-12);
  EXPECT_THROW(m.border_t("L", 1, 1, 70), std::out_of_range);
  EXPECT_THROW(m.border_t("L", 2, -1, 70), std::out_of_range);
  // Flat road: surface is the plain left-normal offset.
  expect_near3(m.surface("L", 30, -2), {30, -2, 0}, 1e-12);
}

TEST(XodrReference, SuperelevationAndElevation) {
  const std::string profiles =
      "<elevationProfile><elevation s=\"0\" a=\"2\" b=\"0.05\" c=\"0\" d=\"0\"/></elevationProfile>"
      "<lateralProfile><superelevation s=\"0\" a=\"0\" b=\"0\" c=\"0\" d=\"0\"/>"
      "<superelevation s=\"10\" a=\"0.1\" b=\"0\" c=\"0\" d=\"0\"/></lateralProfile>\n";
  const RefMap m = load_xml(road("e", 60, "x=\"10\" y=\"-5\" hdg=\"0.7\"", "<line/>", profiles));
  const double s = 20, t = 3, sup = 0.1;
  const Eigen::Vector3d ref = m.reference("e", s);
  const Eigen::Vector3d p = m.surface("e", s, t);
  EXPECT_NEAR(p.x(), ref.x() - t * std::cos(sup) * std::sin(0.7), 1e-12);
  EXPECT_NEAR(p.y(), ref.y() + t * std::cos(sup) * std::cos(0.7), 1e-12);
  EXPECT_NEAR(p.z(), 2 + 0.05 * s + t * std::sin(sup), 1e-12);
  // Before the superelevation record at s = 10 the roll is 0.
  EXPECT_NEAR(m.surface("e", 5, t).z(), 2.25, 1e-12);
}

/// Roads 1 -> junction 100 -> 2 -> (end-to-end) 3, connecting roads 10 and 11.
const char* kLinkMap = R"(
<road id="1" junction="-1" length="100">
  <link><successor elementType="junction" elementId="100"/></link>
  <planView><geometry s="0" x="0" y="0" hdg="0" length="100"><line/></geometry></planView>
  <lanes>
    <laneSection s="0">
      <left><lane id="1" type="driving"><link><successor id="1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></left>
      <center><lane id="0" type="none"/></center>
      <right>
        <lane id="-1" type="driving"><link><successor id="-1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane>
        <lane id="-2" type="sidewalk"><width sOffset="0" a="2" b="0" c="0" d="0"/></lane>
      </right>
    </laneSection>
    <laneSection s="50">
      <left><lane id="1" type="driving"><link><predecessor id="1"/><successor id="1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></left>
      <center><lane id="0" type="none"/></center>
      <right><lane id="-1" type="driving"><link><predecessor id="-1"/><successor id="-1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right>
    </laneSection>
  </lanes>
</road>
<road id="2" junction="-1" length="50">
  <link><predecessor elementType="junction" elementId="100"/><successor elementType="road" elementId="3" contactPoint="end"/></link>
  <planView><geometry s="0" x="120" y="0" hdg="0" length="50"><line/></geometry></planView>
  <lanes><laneSection s="0">
    <left><lane id="1" type="driving"><link><predecessor id="1"/><successor id="-9"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></left>
    <center><lane id="0" type="none"/></center>
    <right><lane id="-1" type="driving"><link><successor id="1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right>
  </laneSection></lanes>
</road>
<road id="3" junction="-1" length="30" rule="LHT">
  <link><successor elementType="road" elementId="2" contactPoint="end"/></link>
  <planView><geometry s="0" x="200" y="0" hdg="3.14159265358979" length="30"><line/></geometry></planView>
  <lanes><laneSection s="0">
    <left><lane id="1" type="driving"><link><successor id="-1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></left>
    <center><lane id="0" type="none"/></center>
    <right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right>
  </laneSection></lanes>
</road>
<road id="10" junction="100" length="20">
  <link><predecessor elementType="road" elementId="1" contactPoint="end"/><successor elementType="road" elementId="2" contactPoint="start"/></link>
  <planView><geometry s="0" x="100" y="0" hdg="0" length="20"><line/></geometry></planView>
  <lanes><laneSection s="0">
    <center><lane id="0" type="none"/></center>
    <right><lane id="-1" type="driving"><link><predecessor id="-1"/><successor id="-1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right>
  </laneSection></lanes>
</road>
<road id="11" junction="100" length="20">
  <link><predecessor elementType="road" elementId="2" contactPoint="start"/><successor elementType="road" elementId="1" contactPoint="end"/></link>
  <planView><geometry s="0" x="120" y="3" hdg="3.14159265358979" length="20"><line/></geometry></planView>
  <lanes><laneSection s="0">
    <center><lane id="0" type="none"/></center>
    <right><lane id="-1" type="driving"><link><predecessor id="1"/></link><width sOffset="0" a="3" b="0" c="0" d="0"/></lane></right>
  </laneSection></lanes>
</road>
<junction id="100" name="j">
  <connection id="0" incomingRoad="1" connectingRoad="10" contactPoint="start">
    <laneLink from="-1" to="-1"/>
    <laneLink from="5" to="-1"/>
  </connection>
  <connection id="1" incomingRoad="2" connectingRoad="11" contactPoint="start"><laneLink from="1" to="-1"/></connection>
  <connection id="2" incomingRoad="2" connectingRoad="10" contactPoint="end"><laneLink from="-1" to="-1"/></connection>
  <connection id="3" incomingRoad="1" connectingRoad="11" contactPoint="end"><laneLink from="1" to="-1"/></connection>
  <connection id="4" incomingRoad="99" connectingRoad="11" contactPoint="end"><laneLink from="1" to="-1"/></connection>
</junction>)";

using End = std::tuple<std::string, std::size_t, int, bool>;
using Pair = std::pair<End, End>;

Pair canonical(const RefLink& l) {
  End a{l.road_a, l.section_a, l.lane_a, l.at_end_a};
  End b{l.road_b, l.section_b, l.lane_b, l.at_end_b};
  return a < b ? Pair{a, b} : Pair{b, a};
}

TEST(XodrReference, LinksFromRoadsAndJunction) {
  const RefMap m = load_xml(kLinkMap);
  EXPECT_TRUE(m.road("3").lht);
  EXPECT_EQ(m.road("10").junction, "100");
  std::set<Pair> got;
  for (const RefLink& l : m.links()) {
    EXPECT_TRUE(got.insert(canonical(l)).second) << "duplicate link " << l.road_a << ":" << l.lane_a;
  }
  const std::vector<RefLink> want = {
      {"1", 0, -1, true, "1", 1, -1, false},  {"1", 0, 1, true, "1", 1, 1, false},
      {"2", 0, -1, true, "3", 0, 1, true},    {"10", 0, -1, false, "1", 1, -1, true},
      {"10", 0, -1, true, "2", 0, -1, false}, {"11", 0, -1, false, "2", 0, 1, false},
      {"11", 0, -1, true, "1", 1, 1, true},  // only declared by junction connection 3
  };
  std::set<Pair> expect;
  for (const RefLink& l : want) expect.insert(canonical(l));
  EXPECT_EQ(got, expect);
}

// ---------------------------------------------------------------- real files

fs::path opendrive_dir() {
#ifdef COOPTRAJ_SHARED_DATA_DIR
  const fs::path configured = fs::path(COOPTRAJ_SHARED_DATA_DIR) / "maps/opendrive";
  if (fs::is_directory(configured)) return configured;
#endif
  // tests/worldmodel/<this file> -> repo -> ../shared/data
  const fs::path from_source = fs::path(__FILE__).parent_path() / "../../../shared/data/maps/opendrive";
  if (fs::is_directory(from_source)) return from_source;
  return fs::path("../shared/data/maps/opendrive");
}

TEST(XodrReference, RealFilesReferenceLineIsContinuous) {
  const fs::path dir = opendrive_dir();
  std::vector<fs::path> files;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".xodr") files.push_back(e.path());
    }
  }
  if (files.empty()) GTEST_SKIP() << "no .xodr files in " << dir << " (shared data absent)";
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.filename().string());
    const RefMap m = RefMap::load(f.string());
    double worst = 0, worst_hdg = 0;
    std::string worst_where = "-";
    std::size_t records = 0;
    for (const RefRoad& r : m.roads()) {
      records += r.geometry.size();
      for (std::size_t i = 0; i + 1 < r.geometry.size(); ++i) {
        const detail::Geometry& g = r.geometry[i];
        const detail::Geometry& next = r.geometry[i + 1];
        const Eigen::Vector3d end = detail::eval_geometry(g, g.length);
        const double gap = std::hypot(end.x() - next.x, end.y() - next.y);
        const double dh = std::remainder(end.z() - next.hdg, 2 * kPi);
        worst_hdg = std::max(worst_hdg, std::abs(dh));
        if (gap > worst) {
          worst = gap;
          worst_where = "road " + r.id + " record " + std::to_string(i);
        }
        EXPECT_LT(gap, 1e-3) << "road " << r.id << " record " << i;
      }
      // Every lane border is finite over each section.
      for (std::size_t k = 0; k < r.sections.size(); ++k) {
        for (const RefLane& l : r.sections[k].lanes) {
          const double mid = 0.5 * (r.sections[k].s0 + r.sections[k].s1);
          EXPECT_TRUE(std::isfinite(m.border_t(r.id, k, l.id, mid)));
        }
      }
    }
    std::cout << "[xodr] " << f.filename().string() << ": " << m.roads().size() << " roads, " << records
              << " geometry records, " << m.links().size() << " lane links, worst position gap " << worst << " m ("
              << worst_where << "), worst heading gap " << worst_hdg << " rad\n";
  }
}

}  // namespace
}  // namespace cooptraj::test::xodr
