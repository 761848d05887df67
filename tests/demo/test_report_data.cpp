// report-data: what the demo's HTML report shows, computed from a small drive
// built here (a straight one-lane road, three vehicles, one ID switch repaired).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cooptraj/metrics/track_eval.hpp"
#include "cooptraj/postprocess/postprocess.hpp"
#include "cooptraj/report/report_data.hpp"
#include "cooptraj/worldmodel/osm.hpp"

namespace cooptraj::report {
namespace {

using nlohmann::json;

constexpr TimestampNs kT0 = 1'780'333'200LL * kNsPerSecond;
constexpr int kTicks = 30;  // 3 s at 10 Hz
constexpr double kSpeed = 20.0;

TimestampNs tick(int k) { return kT0 + k * 100 * kNsPerMs; }

/// One lanelet along +x from 0 to 200 m, y in [0, 3.7]; its left bound is a dashed line.
worldmodel::WorldModel road() {
  const char* xml = R"(<osm version='0.6'>
    <node id='1' lat='0' lon='0'><tag k='local_x' v='0'/><tag k='local_y' v='3.7'/></node>
    <node id='2' lat='0' lon='0'><tag k='local_x' v='200'/><tag k='local_y' v='3.7'/></node>
    <node id='3' lat='0' lon='0'><tag k='local_x' v='0'/><tag k='local_y' v='0'/></node>
    <node id='4' lat='0' lon='0'><tag k='local_x' v='200'/><tag k='local_y' v='0'/></node>
    <way id='10'><nd ref='1'/><nd ref='2'/><tag k='type' v='line_thin'/><tag k='subtype' v='dashed'/></way>
    <way id='11'><nd ref='3'/><nd ref='4'/><tag k='type' v='line_thin'/><tag k='subtype' v='solid'/></way>
    <relation id='20'><member type='way' role='left' ref='10'/><member type='way' role='right' ref='11'/>
      <tag k='type' v='lanelet'/><tag k='subtype' v='road'/></relation>
  </osm>)";
  return worldmodel::WorldModel(worldmodel::load_osm(xml).map);
}

double x_of(std::uint64_t vehicle, int k) {
  const double start = vehicle == 1 ? 10.0 : vehicle == 2 ? 40.0 : 80.0;
  return start + kSpeed * 0.1 * k;
}

output::OutputRow row(std::uint64_t id, int k, double x, double y = 1.85) {
  output::OutputRow r;
  r.id = id;
  r.time_ns = tick(k);
  r.pos_x_sv_m = x;
  r.pos_y_sv_m = y;
  r.dim_x_sv = 4.5;
  r.dim_y_sv = 1.8;
  r.speed_sv = kSpeed;
  return r;
}

class ReportDataTest : public ::testing::Test {
 protected:
  ReportDataTest() : world_(road()) {
    in_.start_ns = kT0;
    in_.agents = {{"cav1", "cav", 1}, {"cav2", "cav", 2}, {"rsu", "rsu", std::nullopt}};
    in_.world = &world_;
    in_.map_name = "sim/map.osm";
    std::vector<metrics::GroundTruthRow> truth;
    std::vector<metrics::TruthVehicleSample> vehicles;
    std::vector<metrics::TruthAgentSample> agents;
    for (int k = 0; k < kTicks; ++k) {
      for (std::uint64_t v = 1; v <= 3; ++v) {
        metrics::TruthVehicleSample s;
        s.id = v;
        s.time_ns = tick(k);
        s.x_m = x_of(v, k);
        s.y_m = 1.85;
        // Vehicle 1 (CAV1 itself) is seen by CAV2 with too few returns; 2 by CAV1; 3 by CAV1 and the RSU.
        s.points_by_agent = v == 1 ? decltype(s.points_by_agent){{"cav2", 5}}
                            : v == 2 ? decltype(s.points_by_agent){{"cav1", 100}}
                                     : decltype(s.points_by_agent){{"cav1", 50}, {"rsu", 30}};
        s.agent = v == 1 ? "cav1" : v == 2 ? "cav2" : "";
        vehicles.push_back(s);
        metrics::GroundTruthRow g;
        g.time_ns = s.time_ns;
        g.id = v;
        g.x_m = s.x_m;
        g.y_m = s.y_m;
        g.length_m = 4.5;
        g.width_m = 1.8;
        g.speed_mps = kSpeed;
        g.max_points = v == 1 ? 5 : v == 2 ? 100 : 50;
        truth.push_back(g);
      }
      metrics::TruthAgentSample a;
      a.agent = "cav1";
      a.time_ns = tick(k);
      a.x_m = x_of(1, k);  // the reference point at the vehicle's centre here, for round numbers
      a.y_m = 1.85;
      agents.push_back(a);
    }
    in_.truth = truth;
    in_.truth_vehicles = vehicles;
    in_.truth_agents = agents;

    // Fused: 7 follows vehicle 2 (+0.2 m; distance_sv only in the first half), vehicle 3 is
    // track 8 until 1.4 s and track 9 from 2.0 s, and track 20 is a false track off the road.
    NamedTable fused{"tracks.csv", {}};
    for (int k = 0; k < kTicks; ++k) {
      output::OutputRow a = row(7, k, x_of(2, k) + 0.2);
      if (k < 15) a.distance_sv = 30.2;
      fused.rows.push_back(a);
      if (k < 15) fused.rows.push_back(row(8, k, x_of(3, k)));
      if (k >= 20) fused.rows.push_back(row(9, k, x_of(3, k)));
      if (k % 10 == 0) fused.rows.push_back(row(20, k, 50.0, 30.0));
    }
    in_.fused = fused;
    // Refined: 8 and 9 linked into 8, the gap filled with reconstructed rows 1.5 - 1.9 s (0.3 m off).
    NamedTable refined{"tracks_refined.csv", {}};
    json forward = json::array(), backward = json::array();
    for (int k = 0; k < kTicks; ++k) {
      refined.rows.push_back(row(7, k, x_of(2, k) + 0.2));
      output::OutputRow r = row(8, k, x_of(3, k) + (k >= 15 && k < 20 ? 0.3 : 0.0));
      r.extra[postprocess::kMergedFromColumn] = k < 15 ? "8" : k >= 20 ? "9" : "";
      r.extra[postprocess::kReconstructedColumn] = k >= 15 && k < 20 ? "1" : "0";
      refined.rows.push_back(r);
      if (k >= 15 && k < 20) {
        forward.push_back({to_seconds(tick(k)), x_of(3, k) + 0.1, 1.85});
        backward.push_back({to_seconds(tick(k)), x_of(3, k) + 0.5, 1.85});
      }
    }
    in_.refined = refined;
    in_.postprocess = {{"linking",
                        {{"links", json::array({{{"old_id", 8}, {"new_id", 9}, {"id_after", 8}, {"kind", "fuzzy"},
                                                  {"gap_s", 0.6}, {"filled_rows", 5}, {"theta", 0.9},
                                                  {"forward", forward}, {"backward", backward}}})}}}};
    in_.detections = std::vector<DetectionPoint>{{tick(0), "cav1", 45, 2}, {tick(0), "cav1", 45, 20},
                                                 {tick(1), "rsu", 90, 1}};
  }

  worldmodel::WorldModel world_;
  ReportInputs in_;
};

TEST_F(ReportDataTest, WritesTheMapLayersInTheMapFrame) {
  const json d = report_data(in_);
  EXPECT_EQ(d["schema"], 1);
  EXPECT_DOUBLE_EQ(d["t0_s"].get<double>(), to_seconds(kT0));
  const json& m = d["map"];
  EXPECT_EQ(m["lanelets"], 1);
  ASSERT_EQ(m["lanelet_polygons"].size(), 1U);
  EXPECT_EQ(m["lanelet_polygons"][0].size(), 4U);
  ASSERT_EQ(m["bounds"].size(), 2U);
  EXPECT_TRUE(m["bounds"][0]["dashed"].get<bool>());
  EXPECT_FALSE(m["bounds"][1]["dashed"].get<bool>());
  EXPECT_EQ(m["extent"], json::array({0.0, 0.0, 200.0, 3.7}));
}

TEST_F(ReportDataTest, ListsTheRowsTheWorldModelCallsOffTheRoad) {
  const json d = report_data(in_);
  const json& t = d["off_road"]["tracks"];
  EXPECT_EQ(t["rule"], "map");  // the table has no lanelet column
  ASSERT_EQ(t["rows"].size(), 3U);
  for (const json& i : t["rows"]) EXPECT_EQ(in_.fused->rows[i.get<std::size_t>()].id, 20U);
  EXPECT_EQ(t["ids_off"], 1);
  EXPECT_EQ(t["ids_total"], 4);
  const json& det = d["off_road"]["detections"];
  EXPECT_EQ(det["rows"], json::array({1}));
  EXPECT_EQ(det["by_agent"]["cav1"], (json{{"off", 1}, {"total", 2}}));
  EXPECT_EQ(det["by_agent"]["rsu"], (json{{"off", 0}, {"total", 1}}));

  // With a lanelet column the table's own verdict counts.
  for (auto& r : in_.fused->rows) r.lanelet_id_sv = r.id == 20 ? 0 : 20;
  EXPECT_EQ(report_data(in_)["off_road"]["tracks"]["rule"], "lanelet_column");
  EXPECT_EQ(report_data(in_)["off_road"]["tracks"]["rows"].size(), 3U);

  // A pedestrian there is one the server kept beside the road: counted apart, drawn with the tracks.
  for (auto& r : in_.fused->rows) {
    if (r.id == 20) r.object_class = ObjectClass::kPedestrian;
  }
  const json people = report_data(in_)["off_road"]["tracks"];
  EXPECT_TRUE(people["rows"].empty());
  EXPECT_EQ(people["people_rows_beside_road"], 3);
}

TEST_F(ReportDataTest, CoverageUsesEvalsMatchingSoItsTotalIsEvalsRecall) {
  const json c = report_data(in_)["coverage"];
  // Seen (>= 20 returns): vehicle 2 by CAV1 alone, vehicle 3 by two agents; vehicle 1 by nobody.
  ASSERT_EQ(c["rows"].size(), 4U);
  EXPECT_EQ(c["rows"][0]["seen_by"], "CAV1 only");
  EXPECT_EQ(c["rows"][0]["vehicle_ticks"], kTicks);
  EXPECT_EQ(c["rows"][1]["seen_by"], "CAV2 only");
  EXPECT_EQ(c["rows"][1]["vehicle_ticks"], 0);
  EXPECT_TRUE(c["rows"][1]["fused_recall"].is_null());
  EXPECT_EQ(c["rows"][3]["seen_by"], "several agents");
  EXPECT_DOUBLE_EQ(c["rows"][3]["fused_recall"].get<double>(), 25.0 / 30.0);  // the 0.5 s gap of vehicle 3
  EXPECT_DOUBLE_EQ(c["rows"][3]["refined_recall"].get<double>(), 1.0);
  EXPECT_EQ(c["total"]["vehicle_ticks"], 2 * kTicks);
  EXPECT_EQ(c["per_agent_ticks"]["cav1"], 2 * kTicks);
  EXPECT_EQ(c["per_agent_ticks"]["rsu"], kTicks);

  std::vector<metrics::GroundTruthRow> truth = *in_.truth;
  metrics::mark_sparse_truth_dont_care(truth, 20);
  const metrics::TrackEvalResult eval = metrics::evaluate_tracks(truth, in_.fused->rows, {});
  EXPECT_DOUBLE_EQ(c["total"]["fused_recall"].get<double>(), eval.recall);
}

TEST_F(ReportDataTest, MeasuresTheFollowedCavsDistanceAndRecomputesMissingCells) {
  const json d = report_data(in_)["distance"];
  EXPECT_EQ(d["reference_agent"], "cav1");
  EXPECT_EQ(d["followed_agent"], "cav2");
  EXPECT_EQ(d["vehicle_id"], "2");
  ASSERT_EQ(d["truth"].size(), static_cast<std::size_t>(kTicks));
  EXPECT_NEAR(d["truth"][5][1].get<double>(), 30.0, 1e-9);
  ASSERT_EQ(d["stages"].size(), 2U);
  const json& fused = d["stages"][0];
  EXPECT_EQ(fused["table"], "tracks.csv");
  EXPECT_EQ(fused["ticks"], kTicks);
  EXPECT_NEAR(fused["rmse_m"].get<double>(), 0.2, 1e-6);
  EXPECT_NEAR(fused["mean_error_m"].get<double>(), 0.2, 1e-6);
  EXPECT_TRUE(fused["recomputed"].get<bool>());           // distance_sv is empty from 1.5 s
  EXPECT_FALSE(fused["series"][0][3].get<bool>());
  EXPECT_TRUE(fused["series"][20][3].get<bool>());
  EXPECT_EQ(fused["track_ids"], json::array({json::array({"7", kTicks})}));
  EXPECT_NEAR(fused["series"][20][0].get<double>(), 2.0, 1e-9);  // seconds since the start
}

TEST_F(ReportDataTest, ShowsTheRepairWithPostprocessingsOwnPredictions) {
  const json r = report_data(in_)["repair"];
  ASSERT_EQ(r["links"].size(), 1U);
  EXPECT_EQ(r["links"][0]["old_id"], "8");
  EXPECT_EQ(r["links"][0]["id_after"], "8");
  const json& ex = r["example"];
  ASSERT_FALSE(ex.contains("note")) << ex.dump();
  EXPECT_EQ(ex["old_id"], "8");
  EXPECT_EQ(ex["new_id"], "9");
  EXPECT_EQ(ex["true_id"], "3");
  EXPECT_NEAR(ex["end"]["t"].get<double>(), 1.4, 1e-9);
  EXPECT_NEAR(ex["start"]["t"].get<double>(), 2.0, 1e-9);
  EXPECT_EQ(ex["filled_rows"], 5);
  ASSERT_EQ(ex["forward"].size(), 5U);
  EXPECT_NEAR(ex["forward"][0][0].get<double>(), 1.5, 1e-6);  // relative time
  EXPECT_NEAR(ex["prediction_disagreement_max_m"].get<double>(), 0.4, 1e-9);
  EXPECT_NEAR(ex["filled_max_error_m"].get<double>(), 0.3, 1e-9);
  EXPECT_NEAR(ex["filled_rmse_m"].get<double>(), 0.3, 1e-9);
  EXPECT_EQ(ex["old_piece"].size(), 15U);  // 3 s window before the gap holds all of track 8
  EXPECT_EQ(ex["new_piece"].size(), 10U);
  EXPECT_EQ(ex["truth"].size(), static_cast<std::size_t>(kTicks));
  EXPECT_EQ(ex["errors"]["after"].size(), 25U);
}

TEST_F(ReportDataTest, AMissingInputCostsOnlyItsSection) {
  in_.truth.reset();
  in_.truth_vehicles.reset();
  in_.postprocess = nullptr;
  in_.world = nullptr;
  const json d = report_data(in_);
  EXPECT_TRUE(d["map"].contains("note"));
  EXPECT_TRUE(d["coverage"].contains("note"));
  EXPECT_TRUE(d["distance"].contains("note"));
  EXPECT_TRUE(d["repair"].contains("note"));
  EXPECT_TRUE(d["off_road"]["detections"].contains("note"));
  EXPECT_EQ(d["off_road"]["tracks"]["rule"], "off_road_column");
}

TEST_F(ReportDataTest, WarnsWhenATableIsOnAnotherClockThanTheTruth) {
  for (auto& r : in_.fused->rows) r.time_ns += 3600 * kNsPerSecond;
  const json w = report_data(in_)["warnings"];
  ASSERT_EQ(w.size(), 1U);
  EXPECT_NE(w[0].get<std::string>().find("tracks.csv"), std::string::npos);
}

}  // namespace
}  // namespace cooptraj::report
