// World model benchmarks.
//
// Cases (stable names, read by cooptraj_bench_summary; one item = one query):
//   worldmodel_point_query                                   WorldModel::query (grid index) on the generated freeway
//   worldmodel_point_query__baseline_linear_scan             the same queries testing every road lanelet
//   worldmodel_point_query_mapping_example                   WorldModel::query on Karlsruhe's mapping_example.osm
//   worldmodel_point_query_mapping_example__baseline_linear_scan
//   worldmodel_load_mapping_example                          load_osm + WorldModel construction of mapping_example.osm
//                                                            (one iteration = one load; ms)
//   worldmodel_load_xodr_town01                              load_opendrive + WorldModel of CARLA Town01 (ms)
//   worldmodel_point_query_xodr_town01                       WorldModel::query on it
//   worldmodel_point_query_xodr_town01__baseline_linear_scan
//   worldmodel_load_xodr_grid_6x6                            the same on a synthetic 6 x 6 city grid
//   worldmodel_point_query_xodr_grid_6x6                     (Town10HD-sized: 36 junctions, 392 connecting
//   worldmodel_point_query_xodr_grid_6x6__baseline_linear_scan   roads; tests/support/xodr_grid.hpp)
//   worldmodel_load_xodr_grid_20x20                          a 400-junction network (10 MB of .xodr) (ms)
// The mapping_example and Town01 cases are registered only when ../shared/data
// has the map (a note on stderr says so otherwise).
//
// Query points are drawn once, before timing, from a fixed seed: 85 % on the
// road (a centerline point moved up to 1.5 m sideways), 15 % anywhere in the
// map's box; headings along the lanelet. The `on_road` counter (outside the
// timed loop) shows that a case and its baseline agree.

#include <benchmark/benchmark.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/sim/freeway.hpp"
#include "cooptraj/worldmodel/opendrive.hpp"
#include "cooptraj/worldmodel/osm.hpp"
#include "cooptraj/worldmodel/world_model.hpp"
#include "xodr_grid.hpp"

namespace {

namespace wm = cooptraj::worldmodel;
namespace sim = cooptraj::sim;

struct QueryPoint {
  double x, y, heading;
};

std::vector<QueryPoint> draw_points(const wm::WorldModel& model, std::size_t n) {
  std::mt19937 rng(424242);
  Eigen::Vector2d lo = model.geometry(0).min, hi = model.geometry(0).max;
  std::vector<std::size_t> road;
  for (std::size_t i = 0; i < model.map().lanelets.size(); ++i) {
    lo = lo.cwiseMin(model.geometry(i).min);
    hi = hi.cwiseMax(model.geometry(i).max);
    if (model.is_road(i)) road.push_back(i);
  }
  std::uniform_real_distribution<double> u01(0, 1), side(-1.5, 1.5);
  std::uniform_int_distribution<std::size_t> pick(0, road.size() - 1);
  std::vector<QueryPoint> points;
  while (points.size() < n) {
    if (u01(rng) < 0.15) {
      points.push_back({lo.x() + u01(rng) * (hi.x() - lo.x()), lo.y() + u01(rng) * (hi.y() - lo.y()), 0.0});
      continue;
    }
    const wm::LaneletGeometry& g = model.geometry(road[pick(rng)]);
    const std::size_t k = std::uniform_int_distribution<std::size_t>(0, g.centre.size() - 2)(rng);
    const Eigen::Vector2d dir = g.centre[k + 1] - g.centre[k];
    if (dir.norm() <= 0) continue;
    const Eigen::Vector2d normal = Eigen::Vector2d(-dir.y(), dir.x()).normalized();
    const Eigen::Vector2d p = g.centre[k] + u01(rng) * dir + side(rng) * normal;
    points.push_back({p.x(), p.y(), std::atan2(dir.y(), dir.x())});
  }
  return points;
}

const wm::WorldModel& freeway_model() {
  static const wm::WorldModel model(sim::make_freeway_map(sim::FreewaySpec{}).map);
  return model;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string& mapping_example_text() {
  static const std::string text =
      read_file(std::string(COOPTRAJ_SHARED_DATA_DIR) + "/maps/lanelet2/mapping_example.osm");
  return text;
}

template <bool kIndexed>
void run_queries(benchmark::State& state, const wm::WorldModel& model) {
  const std::vector<QueryPoint> points = draw_points(model, 4096);
  std::size_t on_road = 0;
  for (const QueryPoint& p : points) {
    on_road += (kIndexed ? model.query(p.x, p.y, p.heading) : model.query_linear_scan(p.x, p.y, p.heading)).on_road;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const QueryPoint& p = points[i++ & 4095];
    const wm::LaneQuery q = kIndexed ? model.query(p.x, p.y, p.heading) : model.query_linear_scan(p.x, p.y, p.heading);
    benchmark::DoNotOptimize(q);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["on_road"] = static_cast<double>(on_road) / static_cast<double>(points.size());
  state.counters["lanelets"] = static_cast<double>(model.map().lanelets.size());
}

void worldmodel_point_query(benchmark::State& state) { run_queries<true>(state, freeway_model()); }
void worldmodel_point_query__baseline_linear_scan(benchmark::State& state) {
  run_queries<false>(state, freeway_model());
}
BENCHMARK(worldmodel_point_query);
BENCHMARK(worldmodel_point_query__baseline_linear_scan);

const bool kMappingExampleRegistered = [] {
  if (mapping_example_text().empty()) {
    std::cerr << "bench_worldmodel: " << COOPTRAJ_SHARED_DATA_DIR
              << "/maps/lanelet2/mapping_example.osm absent: mapping_example cases skipped\n";
    return false;
  }
  static const wm::WorldModel model(wm::load_osm(std::string_view(mapping_example_text())).map);
  benchmark::RegisterBenchmark("worldmodel_point_query_mapping_example",
                               [](benchmark::State& state) { run_queries<true>(state, model); });
  benchmark::RegisterBenchmark("worldmodel_point_query_mapping_example__baseline_linear_scan",
                               [](benchmark::State& state) { run_queries<false>(state, model); });
  benchmark::RegisterBenchmark("worldmodel_load_mapping_example", [](benchmark::State& state) {
    for (auto _ : state) {
      const wm::WorldModel loaded(wm::load_osm(std::string_view(mapping_example_text())).map);
      benchmark::DoNotOptimize(loaded.lane_chains().size());
    }
    state.counters["lanelets"] = 371;
  })->Unit(benchmark::kMillisecond);
  return true;
}();

/// Load (parse, lanelets, world model) and query cases of one OpenDRIVE text.
void register_xodr(const std::string& name, const std::string& text, bool queries) {
  const auto load = [text] { return wm::WorldModel(wm::opendrive::load_opendrive(text).map); };
  benchmark::RegisterBenchmark(("worldmodel_load_xodr_" + name).c_str(), [load](benchmark::State& state) {
    std::size_t lanelets = 0;
    for (auto _ : state) {
      const wm::WorldModel loaded = load();
      lanelets = loaded.map().lanelets.size();
      benchmark::DoNotOptimize(lanelets);
    }
    state.counters["lanelets"] = static_cast<double>(lanelets);
  })->Unit(benchmark::kMillisecond);
  if (!queries) return;
  static std::vector<std::unique_ptr<wm::WorldModel>> models;
  models.push_back(std::make_unique<wm::WorldModel>(load()));
  const wm::WorldModel* model = models.back().get();
  benchmark::RegisterBenchmark(("worldmodel_point_query_xodr_" + name).c_str(),
                               [model](benchmark::State& state) { run_queries<true>(state, *model); });
  benchmark::RegisterBenchmark(("worldmodel_point_query_xodr_" + name + "__baseline_linear_scan").c_str(),
                               [model](benchmark::State& state) { run_queries<false>(state, *model); });
}

const bool kOpenDriveRegistered = [] {
  const std::string town01 = read_file(std::string(COOPTRAJ_SHARED_DATA_DIR) + "/maps/opendrive/carla_Town01.xodr");
  if (town01.empty()) {
    std::cerr << "bench_worldmodel: " << COOPTRAJ_SHARED_DATA_DIR
              << "/maps/opendrive/carla_Town01.xodr absent: Town01 cases skipped\n";
  } else {
    register_xodr("town01", town01, true);
  }
  cooptraj::testing::XodrGridOptions grid;
  grid.rows = grid.cols = 6;
  grid.block_m = 90;
  register_xodr("grid_6x6", cooptraj::testing::make_xodr_grid(grid), true);
  grid.rows = grid.cols = 20;
  grid.block_m = 120;
  register_xodr("grid_20x20", cooptraj::testing::make_xodr_grid(grid), false);
  return true;
}();

}  // namespace
