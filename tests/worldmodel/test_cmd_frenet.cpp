// `fusion_server frenet --map MAP.osm --points IN.csv --out OUT.csv [--latlon]`, run
// in-process through the same CLI11 registration main uses, on files in a temp directory.

#include <gtest/gtest.h>

#include <numbers>

#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <fstream>
#include <sstream>

#include "cmd_frenet.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/sim/freeway.hpp"
#include "cooptraj/worldmodel/osm.hpp"

namespace cooptraj::fusion {
namespace {

namespace wm = cooptraj::worldmodel;
namespace fs = std::filesystem;

int run_cli(std::vector<std::string> args) {
  CLI::App app{"test"};
  const app::SubcommandAction action = add_frenet_command(app);
  std::vector<const char*> argv{"fusion_server"};
  for (const std::string& a : args) argv.push_back(a.c_str());
  app.parse(static_cast<int>(argv.size()), argv.data());
  return action();
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream s(line);
    std::string f;
    while (std::getline(s, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

class FrenetCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("cooptraj_frenet_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    frame_.kind = geodesy::MapFrameConfig::Kind::kUtm;
    frame_.origin = {34.0689, -118.4452, 0.0};
    spec_.start_heading_rad = 0.2;
    std::ofstream map(dir_ / "freeway.osm");
    wm::write_osm(sim::make_freeway_map(spec_).map, map, geodesy::MapFrame(frame_));
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  geodesy::MapFrameConfig frame_;
  sim::FreewaySpec spec_;
};

TEST_F(FrenetCommand, MapFramePointsGetLaneletLaneAndFrenetColumns) {
  const sim::FreewayGeometry geo(spec_);
  {
    std::ofstream in(dir_ / "in.csv");
    in << "id,x,y,heading\n";
    const sim::FreewayPose a = geo.at(50, geo.lane_centre_offset_m(2) + 0.4);
    in << "a," << std::setprecision(12) << a.x_m << ',' << a.y_m << ',' << a.heading_rad << '\n';
    const sim::FreewayPose b = geo.at(900, geo.lane_centre_offset_m(1));
    in << "b," << b.x_m << ',' << b.y_m << ",\n";
    in << "bad,abc,1,0\n";
    const sim::FreewayPose c = geo.at(300, -30);  // 30 m left of the road: off road
    in << "c," << c.x_m << ',' << c.y_m << ",0\n";
  }
  ASSERT_EQ(run_cli({"frenet", "--map", (dir_ / "freeway.osm").string(), "--points", (dir_ / "in.csv").string(),
                     "--out", (dir_ / "out.csv").string(), "--origin-lat", "34.0689", "--origin-lon", "-118.4452"}),
            0);
  const auto rows = read_csv(dir_ / "out.csv");
  ASSERT_EQ(rows.size(), 4U);  // header + 3 rows (the bad one skipped)
  EXPECT_EQ(rows[0], (std::vector<std::string>{"id", "x", "y", "heading", "lanelet_id", "lane_id", "total_lanes", "s",
                                               "d", "on_road"}));
  EXPECT_EQ(rows[1][0], "a");
  EXPECT_EQ(rows[1][5], "2");
  EXPECT_EQ(rows[1][6], "3");
  EXPECT_NEAR(std::stod(rows[1][7]), 50.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[1][8]), 0.4, 1e-3);
  EXPECT_EQ(rows[1][9], "1");
  EXPECT_EQ(rows[2][5], "1");
  EXPECT_NEAR(std::stod(rows[2][7]), geo.offset_arc_length_m(900, geo.lane_centre_offset_m(1)), 1e-2);
  EXPECT_EQ(rows[3][0], "c");
  EXPECT_EQ(rows[3][4], "0");
  EXPECT_EQ(rows[3][7], "");
  EXPECT_EQ(rows[3][9], "0");
}

TEST_F(FrenetCommand, ATableInThePapersFormatIsReadByItsPositionColumns) {
  const sim::FreewayGeometry geo(spec_);
  {
    std::ofstream in(dir_ / "tracks.csv");
    in << "ID,Time,pos_x_sv_m,pos_y_sv_m,heading_sv_m,speed_sv\n";
    const sim::FreewayPose a = geo.at(120, geo.lane_centre_offset_m(3) - 0.5);
    in << "7,1700000000.1," << std::setprecision(12) << a.x_m << ',' << a.y_m << ','
       << a.heading_rad * 180.0 / std::numbers::pi << ",20\n";
  }
  ASSERT_EQ(run_cli({"frenet", "--map", (dir_ / "freeway.osm").string(), "--points", (dir_ / "tracks.csv").string(),
                     "--out", (dir_ / "out.csv").string(), "--origin-lat", "34.0689", "--origin-lon", "-118.4452"}),
            0);
  const auto rows = read_csv(dir_ / "out.csv");
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[1][0], "7");
  EXPECT_EQ(rows[1][7], "3");  // lane_id
  EXPECT_NEAR(std::stod(rows[1][9]), 120.0, 1e-2);   // s
  EXPECT_NEAR(std::stod(rows[1][10]), -0.5, 1e-2);  // d
}

TEST_F(FrenetCommand, LatLonInputUsesTheMapFrame) {
  const sim::FreewayGeometry geo(spec_);
  const geodesy::MapFrame frame(frame_);
  const sim::FreewayPose p = geo.at(120, geo.lane_centre_offset_m(3) - 0.5);
  const geodesy::GeoPoint g = frame.to_geo(Eigen::Vector3d(p.x_m, p.y_m, 0));
  {
    std::ofstream in(dir_ / "in.csv");
    in << std::setprecision(15) << "lat,lon\n" << g.latitude_deg << ',' << g.longitude_deg << '\n';
  }
  // No --origin: the map's own frame (UTM at its first node) differs from frame_, but
  // lat/lon inputs are projected with the same frame as the map, so the answer is the same.
  ASSERT_EQ(run_cli({"frenet", "--map", (dir_ / "freeway.osm").string(), "--points", (dir_ / "in.csv").string(),
                     "--out", (dir_ / "out.csv").string(), "--latlon"}),
            0);
  const auto rows = read_csv(dir_ / "out.csv");
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[1][3], "3");
  EXPECT_NEAR(std::stod(rows[1][5]), 120.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[1][6]), -0.5, 1e-3);
}

TEST_F(FrenetCommand, MissingColumnsAndMissingFilesAreClearErrors) {
  {
    std::ofstream in(dir_ / "in.csv");
    in << "east,north\n1,2\n";
  }
  EXPECT_THROW(run_cli({"frenet", "--map", (dir_ / "freeway.osm").string(), "--points", (dir_ / "in.csv").string(),
                        "--out", (dir_ / "out.csv").string()}),
               ConfigError);
  EXPECT_THROW(run_cli({"frenet", "--map", (dir_ / "nope.osm").string(), "--points", (dir_ / "in.csv").string(),
                        "--out", (dir_ / "out.csv").string()}),
               IoError);
  {
    std::ofstream bad(dir_ / "bad.osm");
    bad << "<osm>\n<way id='1'><nd ref='5'/></way>\n</osm>\n";
  }
  try {
    run_cli({"frenet", "--map", (dir_ / "bad.osm").string(), "--points", (dir_ / "in.csv").string(), "--out",
             (dir_ / "out.csv").string()});
    ADD_FAILURE() << "no error";
  } catch (const wm::MapError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.osm:2: way 1: references missing node 5"), std::string::npos) << e.what();
  }
}

TEST_F(FrenetCommand, OpenDriveMapGivesLaneColumnsAndRoadSAndT) {
  // A 100 m quarter circle of radius 100 m (about (0, 100)), one driving lane and a sidewalk each side.
  {
    std::ofstream xodr(dir_ / "arc.xodr");
    xodr << "<OpenDRIVE><header revMajor='1' revMinor='6'><geoReference><![CDATA[+proj=tmerc +lat_0=48 "
            "+lon_0=11 +k=1 +x_0=0 +y_0=0 +ellps=WGS84]]></geoReference></header>"
            "<road id='12' length='157.07963267948966' junction='-1'><planView><geometry s='0' x='0' y='0' "
            "hdg='0' length='157.07963267948966'><arc curvature='0.01'/></geometry></planView><lanes>"
            "<laneSection s='0'><left><lane id='1' type='driving'><width sOffset='0' a='3.5' b='0' c='0' "
            "d='0'/></lane><lane id='2' type='sidewalk'><width sOffset='0' a='2' b='0' c='0' d='0'/></lane>"
            "</left><center><lane id='0' type='none'/></center><right><lane id='-1' type='driving'><width "
            "sOffset='0' a='3.5' b='0' c='0' d='0'/></lane><lane id='-2' type='sidewalk'><width sOffset='0' "
            "a='2' b='0' c='0' d='0'/></lane></right></laneSection></lanes></road></OpenDRIVE>";
  }
  // Points at s = 50 m (angle 0.5 rad), t = -1.75 (right lane), +1.75 (left lane), -4.5 (sidewalk).
  const auto at = [](double s, double t) {
    const double a = s / 100.0;
    const double r = 100.0 - t;
    return std::pair(r * std::sin(a), 100.0 - r * std::cos(a));
  };
  {
    std::ofstream in(dir_ / "in.csv");
    in << std::setprecision(12) << "id,x,y\n";
    for (const auto& [id, t] : {std::pair("right", -1.75), std::pair("left", 1.75), std::pair("walk", -4.5)}) {
      const auto [x, y] = at(50, t);
      in << id << ',' << x << ',' << y << '\n';
    }
  }
  ASSERT_EQ(run_cli({"frenet", "--map", (dir_ / "arc.xodr").string(), "--points", (dir_ / "in.csv").string(),
                     "--out", (dir_ / "out.csv").string(), "--road-st"}),
            0);
  const auto rows = read_csv(dir_ / "out.csv");
  ASSERT_EQ(rows.size(), 4U);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"id", "x", "y", "lanelet_id", "lane_id", "total_lanes", "s", "d",
                                               "on_road", "road_id", "road_s", "road_t"}));
  // Right lane: drives along s, lane 1 of 1; lane s is along its centre line (radius 101.75 m).
  EXPECT_EQ(rows[1][4], "1");
  EXPECT_EQ(rows[1][5], "1");
  EXPECT_NEAR(std::stod(rows[1][6]), 0.5 * 101.75, 0.02);
  EXPECT_NEAR(std::stod(rows[1][7]), 0.0, 0.02);
  EXPECT_EQ(rows[1][9], "12");
  EXPECT_NEAR(std::stod(rows[1][10]), 50.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[1][11]), -1.75, 1e-3);
  // Left lane: drives against s, so its lane s runs from the road's end.
  EXPECT_EQ(rows[2][4], "1");
  EXPECT_NEAR(std::stod(rows[2][6]), (157.07963267948966 - 50.0) / 100.0 * 98.25, 0.02);
  EXPECT_NEAR(std::stod(rows[2][10]), 50.0, 1e-3);
  EXPECT_NEAR(std::stod(rows[2][11]), 1.75, 1e-3);
  // Sidewalk: a walkway lanelet, off the road.
  EXPECT_EQ(rows[3][4], "0");
  EXPECT_EQ(rows[3][8], "0");
  // lat/lon without an origin: the geoReference places the map (a local ENU frame at its 0, 0).
  {
    std::ofstream in(dir_ / "ll.csv");
    in << "lat,lon\n48.0000001,11.0000001\n";
  }
  ASSERT_EQ(run_cli({"frenet", "--map", (dir_ / "arc.xodr").string(), "--points", (dir_ / "ll.csv").string(),
                     "--out", (dir_ / "ll_out.csv").string(), "--latlon"}),
            0);
  const auto ll = read_csv(dir_ / "ll_out.csv");
  ASSERT_EQ(ll.size(), 2U);
  EXPECT_EQ(ll[1][7], "1") << "a point 1 cm from the start of the reference line is on the road";
  // --road-st needs an OpenDRIVE map.
  EXPECT_THROW(run_cli({"frenet", "--map", (dir_ / "freeway.osm").string(), "--points", (dir_ / "in.csv").string(),
                        "--out", (dir_ / "out.csv").string(), "--road-st"}),
               ConfigError);
}

}  // namespace
}  // namespace cooptraj::fusion
