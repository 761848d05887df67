#include <gtest/gtest.h>

#include <string>

#include "cooptraj/common/error.hpp"
#include "cooptraj/sim/scenario.hpp"

namespace cooptraj::sim {
namespace {

TEST(Scenario, EmptyFileGivesTheDefaultExperiment) {
  const ScenarioSpec s = parse_scenario("", "empty.yaml", "/base");
  ASSERT_EQ(s.agents.size(), 3U);
  EXPECT_EQ(s.agents[0].id, "cav1");
  EXPECT_EQ(s.agents[1].follow, "cav1");
  EXPECT_DOUBLE_EQ(s.agents[1].follow_gap_m, 40);
  EXPECT_EQ(s.agents[2].kind, AgentKind::kRsu);
  EXPECT_FALSE(s.agents[2].can.enabled);
  EXPECT_EQ(s.agents[0].can.dbc, std::filesystem::path("/dbc/cooptraj_sim_tesla.dbc"));
  EXPECT_EQ(s.agents[0].can.mapping, std::filesystem::path("/can/cav1_tesla.yaml"));
  EXPECT_EQ(s.agents[0].can.udp_port, 3101);  // --live cannelloni ports
  EXPECT_EQ(s.agents[1].can.udp_port, 3102);
  EXPECT_EQ(s.traffic.types.size(), 4U);
  EXPECT_EQ(s.road.freeway.lanes, 3);
}

TEST(Scenario, AnAgentsDbcFilesAreRelativeToTheScenarioFolder) {
  const ScenarioSpec s = parse_scenario("agents:\n  - {id: cav1, lane: 2, can: {dbc: ../dbc/a.dbc, mapping: /abs/m.yaml}}\n",
                                        "s.yaml", "/deploy/sim/scenarios");
  ASSERT_EQ(s.agents.size(), 1U);
  EXPECT_EQ(s.agents[0].can.dbc, std::filesystem::path("/deploy/sim/dbc/a.dbc"));
  EXPECT_EQ(s.agents[0].can.mapping, std::filesystem::path("/abs/m.yaml"));
}

TEST(Scenario, ReadsNestedKeys) {
  const ScenarioSpec s = parse_scenario(R"(
name: test
seed: 7
road: {grade: 0.02, freeway: {lanes: 4, curve_radius_m: 600}}
traffic:
  vehicles: 10
  slowdowns: [{at_s: 5, lane: 2}]
agents:
  - {id: a, lane: 3, lidar: {mount: {x: 1, z: 2}, rpm: 900}, can: {udp_port: 4000}}
  - {id: b, follow: a, gnss: {format: novatel}}
)", "t.yaml");
  EXPECT_EQ(s.seed, 7U);
  EXPECT_EQ(s.road.freeway.lanes, 4);
  EXPECT_DOUBLE_EQ(s.road.freeway.curve_radius_m, 600);
  EXPECT_DOUBLE_EQ(s.road.grade, 0.02);
  ASSERT_EQ(s.traffic.slowdowns.size(), 1U);
  EXPECT_EQ(s.traffic.slowdowns[0].lane, 2);
  ASSERT_EQ(s.agents.size(), 2U);
  EXPECT_DOUBLE_EQ(s.agents[0].lidar.mount.z, 2);
  EXPECT_DOUBLE_EQ(s.agents[0].lidar.rpm, 900);
  EXPECT_EQ(s.agents[1].gnss.format, GnssSpec::Format::kNovatel);
  EXPECT_FALSE(s.agents[1].can.enabled);  // no DBC given
  EXPECT_EQ(s.agents[0].can.udp_port, 4000);
  EXPECT_EQ(s.agents[1].can.udp_port, 0);  // none: can.log only
}

TEST(Scenario, GnssDegradationIsOffByDefaultAndReadsOutagesFloatAndJumps) {
  const ScenarioSpec d = parse_scenario("", "empty.yaml", "/base");
  for (const AgentSpec& a : d.agents) {
    EXPECT_TRUE(a.gnss.degradation.outages.empty());
    EXPECT_TRUE(a.gnss.degradation.rtk_float.empty());
    EXPECT_TRUE(a.gnss.degradation.multipath.empty());
    EXPECT_FALSE(a.gnss.degradation.in_outage(10));
  }
  const ScenarioSpec s = parse_scenario(R"(
agents:
  - id: a
    gnss:
      degradation:
        outages: [{start_s: 20, end_s: 40}]
        rtk_float: [{start_s: 0, end_s: 20}, {start_s: 40, end_s: 60}]
        rtk_float_sigma_m: 0.05
        multipath: [{at_s: 50, duration_s: 2, east_m: 3, up_m: -1}]
)", "t.yaml");
  const GnssDegradationSpec& g = s.agents[0].gnss.degradation;
  ASSERT_EQ(g.outages.size(), 1U);
  EXPECT_FALSE(g.in_outage(19.99));
  EXPECT_TRUE(g.in_outage(20));
  EXPECT_TRUE(g.in_outage(39.99));
  EXPECT_FALSE(g.in_outage(40));
  ASSERT_EQ(g.rtk_float.size(), 2U);
  EXPECT_DOUBLE_EQ(g.rtk_float[1].start_s, 40);
  EXPECT_DOUBLE_EQ(g.rtk_float_sigma_m, 0.05);
  ASSERT_EQ(g.multipath.size(), 1U);
  EXPECT_DOUBLE_EQ(g.multipath[0].east_m, 3);
  EXPECT_DOUBLE_EQ(g.multipath[0].north_m, 0);
  EXPECT_DOUBLE_EQ(g.multipath[0].up_m, -1);
}

void expect_error(const std::string& yaml, const std::string& fragment) {
  try {
    (void)parse_scenario(yaml, "bad.yaml");
    ADD_FAILURE() << "no error for: " << yaml;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(Scenario, BadFilesNameFileAndKey) {
  expect_error("traffic: {vehicels: 3}", "traffic.vehicels");
  expect_error("agents: [{id: a, gnss: {degradation: {outages: [{start_s: 5, end_s: 2}]}}}]", "end_s");
  expect_error("agents: [{id: a, gnss: {degradation: {outage: []}}}]", "degradation.outage");
  expect_error("road: {freeway: {lanes: 0}}", "road.freeway.lanes");
  expect_error("agents: [{id: a}, {id: a}]", "duplicate agent id");
  expect_error("agents: [{id: a, follow: x}]", "unknown agent 'x'");
  expect_error("agents: [{id: a, lane: 5}]", "lane 5");
  expect_error("agents: [{id: 'a b'}]", "agents[0].id");
  expect_error("traffic: {desired_speed_min_mps: 30, desired_speed_max_mps: 20}", "desired_speed_min_mps");
  expect_error("seed: [1]", "seed");
  expect_error("agents: [{id: a, can: {udp_port: 0}}]", "agents[0].can.udp_port");
  expect_error("agents: [{id: a, can: {udp_port: 70000}}]", "agents[0].can.udp_port");
}

}  // namespace
}  // namespace cooptraj::sim
