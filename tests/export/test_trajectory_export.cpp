// NGSIM and highD exports: car-following relations recomputed independently
// from the simulator's analytic freeway (arc lengths at constant offsets, not
// the world model), with and without the map, and the files' columns, units
// and counts.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/export/trajectory_export.hpp"
#include "cooptraj/sim/freeway.hpp"

namespace cooptraj::trajexport {
namespace {

constexpr double kLength = 4.6;

/// A vehicle on the analytic freeway: lane, reference-line position u, speed along the lane.
struct Placed {
  std::uint64_t id;
  int lane;
  double u_m;
  double v_mps;
  ObjectClass cls = ObjectClass::kCar;
};

class ExportOnFreeway : public ::testing::Test {
 protected:
  ExportOnFreeway() : geo_(spec_), model_(sim::make_freeway_map(spec_).map) {}

  /// The lane-chain s of a vehicle: arc length at its lane centre's offset.
  double s_of(const Placed& p) const { return geo_.offset_arc_length_m(p.u_m, geo_.lane_centre_offset_m(p.lane)); }

  output::OutputRow row(const Placed& p, TimestampNs t) const {
    const sim::FreewayPose pose = geo_.at(p.u_m, geo_.lane_centre_offset_m(p.lane));
    output::OutputRow r;
    r.id = p.id;
    r.time_ns = t;
    r.pos_x_sv_m = pose.x_m;
    r.pos_y_sv_m = pose.y_m;
    r.heading_sv_m_deg = pose.heading_rad * 180.0 / M_PI;
    r.dim_x_sv = p.cls == ObjectClass::kTruck ? 12.0 : kLength;
    r.dim_y_sv = 1.9;
    r.dim_z_sv = 1.5;
    r.speed_sv = p.v_mps;
    r.vel_x_sv_m = p.v_mps * std::cos(pose.heading_rad);
    r.vel_y_sv_m = p.v_mps * std::sin(pose.heading_rad);
    r.acc_sv = 0.5;
    r.object_class = p.cls;
    // The table's own lane columns, for the export without a map.
    r.lane_id_sv = p.lane;
    r.total_lanes = spec_.lanes;
    r.pos_x_sv_f = s_of(p);
    r.pos_y_sv_f = 0.0;
    return r;
  }

  sim::FreewaySpec spec_;
  sim::FreewayGeometry geo_;
  worldmodel::WorldModel model_;
};

TEST_F(ExportOnFreeway, NeighboursAndGapsMatchTheAnalyticRoadWithAndWithoutTheMap) {
  // Lane 2: a follower, the ego, its leader on the curve; lane 1 beside and ahead; lane 3 behind.
  const std::vector<Placed> placed = {
      {1, 2, 640, 25},  // ego (straight into the curve)
      {2, 2, 700, 22},  // preceding: 60 m ahead, slower
      {3, 2, 600, 26},  // following
      {4, 1, 641, 25},  // left alongside (1 m apart < vehicle length)
      {5, 1, 690, 24},  // left preceding
      {6, 3, 610, 27},  // right following
      {7, 2, 1000, 20},  // ahead of 2 but 300 m: beyond max_gap
      {8, 3, 645, 1.2, ObjectClass::kPedestrian},  // left out
  };
  std::vector<output::OutputRow> rows;
  for (int frame = 0; frame < 3; ++frame) {
    for (Placed p : placed) {
      p.u_m += p.v_mps * 0.1 * frame;
      rows.push_back(row(p, 1'780'000'000'000'000'000 + frame * 100'000'000LL));
    }
  }
  const ExportConfig config;
  const Frames frames = number_frames(rows);
  EXPECT_EQ(frames.period_ns, 100'000'000);
  EXPECT_EQ(frames.frame.front(), 1);
  EXPECT_EQ(frames.frame.back(), 3);

  for (const bool with_map : {true, false}) {
    const std::vector<LanePosition> positions =
        with_map ? lane_positions_from_map(rows, model_) : lane_positions_from_table(rows, config);
    const std::vector<Relations> rel = car_following(rows, positions, frames, config);
    for (std::size_t i = 0; i < rows.size(); i += placed.size()) {  // each frame's ego
      const std::size_t frame = i / placed.size();
      SCOPED_TRACE(std::string(with_map ? "map" : "table") + " frame " + std::to_string(frame));
      const Relations& e = rel[i];
      EXPECT_EQ(e.preceding, 2u);
      EXPECT_EQ(e.following, 3u);
      EXPECT_EQ(e.left_alongside, 4u);
      EXPECT_EQ(e.left_preceding, 5u);
      EXPECT_EQ(e.left_following, 0u);
      EXPECT_EQ(e.right_following, 6u);
      EXPECT_EQ(e.right_preceding, 0u);
      EXPECT_EQ(e.right_alongside, 0u);
      // Gaps from the analytic arc lengths of the lane centre.
      Placed ego = placed[0], lead = placed[1];
      ego.u_m += ego.v_mps * 0.1 * static_cast<double>(frame);
      lead.u_m += lead.v_mps * 0.1 * static_cast<double>(frame);
      const double ds = s_of(lead) - s_of(ego);
      EXPECT_NEAR(e.dhw_m, ds - kLength, 0.02);
      EXPECT_NEAR(e.space_headway_m, ds, 0.02);
      EXPECT_NEAR(e.thw_s, (ds - kLength) / 25.0, 1e-3);
      EXPECT_NEAR(e.ttc_s, (ds - kLength) / (25.0 - 22.0), 0.01);
      EXPECT_NEAR(e.preceding_v_mps, 22.0, 1e-3);  // along the map lane: its polyline direction
      // The leader's own leader is 300 m away: none. The pedestrian is no vehicle.
      EXPECT_EQ(rel[i + 1].preceding, 0u);
      EXPECT_EQ(rel[i + 1].dhw_m, 0.0);
      EXPECT_FALSE(positions[i + 7].valid);
      // Lateral position: lane 2's centre is 1.5 lane widths from the left edge.
      EXPECT_NEAR(positions[i].lateral_m, 1.5 * spec_.lane_width_m, 0.02);
    }
  }
}

TEST_F(ExportOnFreeway, NgsimAndHighdFilesHaveTheirColumnsUnitsAndCounts) {
  const std::vector<Placed> placed = {{11, 1, 100, 20}, {12, 1, 130, 20}, {13, 3, 115, 30, ObjectClass::kTruck}};
  std::vector<output::OutputRow> rows;
  for (int frame = 0; frame < 5; ++frame) {
    for (Placed p : placed) {
      if (p.id == 12 && frame == 4) continue;  // leaves a frame early
      p.u_m += p.v_mps * 0.1 * frame;
      rows.push_back(row(p, 1'780'000'000'000'000'000 + frame * 100'000'000LL));
    }
  }
  rows.push_back(row({14, 2, 5000, 20}, 1'780'000'000'000'000'000));  // beyond the road: off the lanes
  ExportConfig config;
  const Frames frames = number_frames(rows);
  const std::vector<LanePosition> positions = lane_positions_from_map(rows, model_);
  const std::vector<Relations> rel = car_following(rows, positions, frames, config);

  std::ostringstream ngsim;
  const ExportSummary s = write_ngsim(ngsim, rows, positions, rel, frames, config);
  EXPECT_EQ(s.rows, 14u);
  EXPECT_EQ(s.vehicles, 3u);
  EXPECT_EQ(s.off_lanes, 1u);
  EXPECT_EQ(s.with_preceding, 4u);  // vehicle 11 behind 12 in frames 1-4
  std::istringstream lines(ngsim.str());
  std::string header, first;
  std::getline(lines, header);
  std::getline(lines, first);
  EXPECT_EQ(header,
            "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,"
            "v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway");
  std::vector<std::string> cells;
  std::stringstream cs(first);
  for (std::string c; std::getline(cs, c, ',');) cells.push_back(c);
  ASSERT_EQ(cells.size(), 18u);
  EXPECT_EQ(cells[0], "11");
  EXPECT_EQ(cells[1], "1");
  EXPECT_EQ(cells[2], "5");
  EXPECT_EQ(cells[3], "1780000000000");  // ms
  EXPECT_NEAR(std::stod(cells[4]), 0.5 * spec_.lane_width_m / 0.3048, 0.1);  // feet
  EXPECT_NEAR(std::stod(cells[8]), kLength / 0.3048, 0.01);
  EXPECT_EQ(cells[10], "2");
  EXPECT_NEAR(std::stod(cells[11]), 20.0 / 0.3048, 0.01);
  EXPECT_EQ(cells[14], "12");
  EXPECT_NEAR(std::stod(cells[16]), 30.0 / 0.3048, 0.1);  // front to front, same lengths: 30 m
  EXPECT_NEAR(std::stod(cells[17]), 1.5, 0.01);

  std::ostringstream recording, meta, tracks;
  const ExportSummary h = write_highd(recording, meta, tracks, rows, positions, rel, frames, {0, 3.7, 7.4, 11.1}, config);
  EXPECT_EQ(h.rows, 14u);
  std::istringstream t(tracks.str());
  std::getline(t, header);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), 24);
  EXPECT_EQ(header.substr(0, 38), "frame,id,x,y,width,height,xVelocity,yV");
  std::getline(t, first);
  EXPECT_EQ(first.substr(0, 5), "1,11,");  // ordered by frame, then id
  std::istringstream m(meta.str());
  std::getline(m, header);
  std::string truck_line;
  for (std::string line; std::getline(m, line);) {
    if (line.rfind("13,", 0) == 0) truck_line = line;
  }
  EXPECT_NE(truck_line.find(",Truck,2,"), std::string::npos) << truck_line;
  EXPECT_NE(truck_line.find("12.00,1.90,1,5,5,"), std::string::npos) << truck_line;
  std::istringstream rm(recording.str());
  std::getline(rm, header);
  std::string rec;
  std::getline(rm, rec);
  EXPECT_EQ(rec.substr(0, 8), "1,10.00,");
  EXPECT_NE(rec.find(",3,2,1,,0.00;3.70;7.40;11.10"), std::string::npos) << rec;
}

TEST_F(ExportOnFreeway, LaneMarkingsComeFromTheMap) {
  const sim::FreewayPose p = geo_.at(600, geo_.lane_centre_offset_m(2));  // past the on-ramp
  const std::vector<double> m = lane_markings_at(model_, p.x_m, p.y_m, p.heading_rad);
  ASSERT_EQ(m.size(), 4u);
  for (std::size_t k = 0; k < m.size(); ++k) EXPECT_NEAR(m[k], static_cast<double>(k) * spec_.lane_width_m, 0.01);
}

}  // namespace
}  // namespace cooptraj::trajexport
