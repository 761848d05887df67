// The demo report's computed data (see report_data.hpp).

#include "cooptraj/report/report_data.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <unordered_map>
#include <utility>

#include "cooptraj/metrics/track_eval.hpp"
#include "cooptraj/postprocess/postprocess.hpp"

namespace cooptraj::report {

namespace {

using nlohmann::json;

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

json note(const std::string& text) { return json{{"note", text}}; }

/// Millimetres / milliseconds are enough for drawing, and keep the file small.
double r3(double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : 0.0; }

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool extra_flag(const output::OutputRow& r, const char* column) {
  const auto it = r.extra.find(column);
  return it != r.extra.end() && (it->second == "1" || it->second == "true");
}

std::string extra_text(const output::OutputRow& r, const char* column) {
  const auto it = r.extra.find(column);
  return it == r.extra.end() ? std::string() : it->second;
}

/// Seconds since the drive's start.
struct Clock {
  TimestampNs t0 = 0;
  [[nodiscard]] double rel(TimestampNs t) const { return r3(to_seconds(t - t0)); }
  [[nodiscard]] double rel_s(double epoch_s) const { return r3(epoch_s - to_seconds(t0)); }
};

json point(double x, double y) { return json::array({r3(x), r3(y)}); }
json txy(const Clock& c, TimestampNs t, double x, double y) { return json::array({c.rel(t), r3(x), r3(y)}); }

// ----------------------------------------------------------------------------------------------
// Map layers and the on-road test
// ----------------------------------------------------------------------------------------------

json map_section(const ReportInputs& in) {
  if (in.world == nullptr) return note("sim/map.osm missing or unreadable: no map view.");
  const worldmodel::LaneletMap& map = in.world->map();
  if (map.lanelets.empty()) return note(in.map_name + " has no lanelets: no map view.");
  json polygons = json::array(), bounds = json::array();
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  std::set<std::size_t> drawn;
  for (std::size_t i = 0; i < map.lanelets.size(); ++i) {
    json poly = json::array();
    for (const Eigen::Vector2d& p : in.world->geometry(i).polygon) poly.push_back(point(p.x(), p.y()));
    polygons.push_back(std::move(poly));
    for (const std::size_t ls : {map.lanelets[i].left, map.lanelets[i].right}) {
      if (!drawn.insert(ls).second) continue;
      const worldmodel::LineString& line = map.line_strings[ls];
      json pts = json::array();
      for (const std::size_t k : line.points) {
        const auto& p = map.points[k];
        pts.push_back(point(p.x_m, p.y_m));
        x0 = std::min(x0, p.x_m);
        y0 = std::min(y0, p.y_m);
        x1 = std::max(x1, p.x_m);
        y1 = std::max(y1, p.y_m);
      }
      const bool dashed = worldmodel::attribute_or(line.attributes, "subtype", "") == "dashed" ||
                          worldmodel::attribute_or(line.attributes, "type", "") == "virtual";
      bounds.push_back({{"points", std::move(pts)}, {"dashed", dashed}});
    }
  }
  return {{"file", in.map_name},
          {"lanelets", map.lanelets.size()},
          {"on_road_margin_m", in.world->config().on_road_margin_m},
          {"extent", json::array({r3(x0), r3(y0), r3(x1), r3(y1)})},
          {"lanelet_polygons", std::move(polygons)},
          {"bounds", std::move(bounds)}};
}

/// Rows of a track table off the road: by its lanelet column where it has one
/// (the server wrote it with a map), else by the world model. Pedestrians and
/// cyclists beside the road are kept by the server and counted apart.
json off_road_tracks(const NamedTable& table, const worldmodel::WorldModel* world) {
  const bool lanelets = std::any_of(table.rows.begin(), table.rows.end(), [](const output::OutputRow& r) {
    return r.lanelet_id_sv && *r.lanelet_id_sv != 0;
  });
  std::string rule = lanelets ? "lanelet_column" : world != nullptr ? "map" : "off_road_column";
  json rows = json::array();
  std::set<std::uint64_t> ids, off_ids;
  std::size_t people_beside_road = 0;
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const output::OutputRow& r = table.rows[i];
    ids.insert(r.id);
    bool off = extra_flag(r, "off_road");
    if (lanelets) {
      off = off || !r.lanelet_id_sv || *r.lanelet_id_sv == 0;
    } else if (world != nullptr) {
      off = off || !world->query(r.pos_x_sv_m, r.pos_y_sv_m, r.heading_sv_m_deg * kRadPerDeg).on_road;
    }
    if (!off) continue;
    if (r.object_class == ObjectClass::kPedestrian || r.object_class == ObjectClass::kCyclist) {
      ++people_beside_road;
      continue;
    }
    rows.push_back(i);
    off_ids.insert(r.id);
  }
  return {{"table", table.name},
          {"rule", rule},
          {"rows", std::move(rows)},
          {"rows_total", table.rows.size()},
          {"ids_off", off_ids.size()},
          {"ids_total", ids.size()},
          {"people_rows_beside_road", people_beside_road}};
}

json off_road_detections(const std::vector<DetectionPoint>& detections, const worldmodel::WorldModel& world) {
  json rows = json::array();
  std::map<std::string, std::pair<std::size_t, std::size_t>> by_agent;  // off, total
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const DetectionPoint& d = detections[i];
    auto& counts = by_agent[d.agent];
    ++counts.second;
    if (world.query(d.x_m, d.y_m).on_road) continue;
    ++counts.first;
    rows.push_back(i);
  }
  json agents = json::object();
  for (const auto& [agent, counts] : by_agent) agents[agent] = {{"off", counts.first}, {"total", counts.second}};
  return {{"table", "detections.csv"}, {"rows", std::move(rows)}, {"rows_total", detections.size()},
          {"by_agent", std::move(agents)}};
}

// ----------------------------------------------------------------------------------------------
// Matches (fusion_server eval's)
// ----------------------------------------------------------------------------------------------

struct StageMatches {
  bool available = false;
  std::map<std::pair<TimestampNs, std::uint64_t>, metrics::TrackMatch> by_truth;  ///< (tick, truth id)
  std::unordered_map<std::size_t, std::uint64_t> truth_of_row;                    ///< table row -> truth id
};

StageMatches match(const std::vector<metrics::GroundTruthRow>& truth, const std::optional<NamedTable>& table,
                   const ReportSettings& s) {
  StageMatches out;
  if (!table) return out;
  out.available = true;
  metrics::TrackEvalConfig config;
  config.max_center_distance_m = s.gate_m;
  std::vector<metrics::TrackMatch> matches;
  (void)metrics::evaluate_tracks(truth, table->rows, config, &matches);
  for (const metrics::TrackMatch& m : matches) {
    out.by_truth.emplace(std::make_pair(m.time_ns, m.truth_id), m);
    out.truth_of_row.emplace(m.track_row, m.truth_id);
  }
  return out;
}

// ----------------------------------------------------------------------------------------------
// Coverage by agent
// ----------------------------------------------------------------------------------------------

json coverage_section(const ReportInputs& in, const ReportSettings& s, const StageMatches& fused,
                      const StageMatches& refined) {
  if (!in.truth_vehicles) return note("truth_vehicles.csv missing: no coverage analysis.");
  const auto& truth = *in.truth_vehicles;
  if (std::none_of(truth.begin(), truth.end(), [](const auto& v) { return !v.points_by_agent.empty(); })) {
    return note("truth_vehicles.csv has no visible_by values: no coverage analysis.");
  }
  std::vector<std::string> agents;
  std::set<std::string> seen_agents;
  for (const auto& v : truth) {
    for (const auto& [a, n] : v.points_by_agent) seen_agents.insert(a);
  }
  for (const AgentInfo& a : in.agents) {
    if (seen_agents.count(a.id)) agents.push_back(a.id);
  }
  if (agents.empty()) agents.assign(seen_agents.begin(), seen_agents.end());

  struct Category {
    std::string name;
    std::size_t ticks = 0, fused = 0, refined = 0;
    std::set<std::uint64_t> vehicles = {};
  };
  std::vector<Category> cats;
  for (const std::string& a : agents) cats.push_back(Category{.name = upper(a) + " only"});
  cats.push_back(Category{.name = "several agents"});
  Category total{.name = "all"};
  std::map<std::string, std::size_t> per_agent;
  for (const auto& v : truth) {
    std::vector<std::string> seen;
    for (const auto& [a, n] : v.points_by_agent) {
      if (n >= s.min_points) seen.push_back(a);
    }
    if (seen.empty()) continue;
    const std::string name = seen.size() == 1 ? upper(seen.front()) + " only" : "several agents";
    auto it = std::find_if(cats.begin(), cats.end(), [&](const Category& c) { return c.name == name; });
    if (it == cats.end()) it = cats.insert(cats.end() - 1, Category{.name = name});
    const auto key = std::make_pair(v.time_ns, v.id);
    const bool f = fused.by_truth.count(key) > 0, r = refined.by_truth.count(key) > 0;
    for (Category* c : {&*it, &total}) {
      ++c->ticks;
      c->vehicles.insert(v.id);
      c->fused += f ? 1 : 0;
      c->refined += r ? 1 : 0;
    }
    for (const std::string& a : seen) ++per_agent[a];
  }
  const auto recall = [](std::size_t n, std::size_t of, bool available) {
    return available && of > 0 ? json(static_cast<double>(n) / static_cast<double>(of)) : json(nullptr);
  };
  json rows = json::array();
  for (const Category& c : cats) {
    rows.push_back({{"seen_by", c.name},
                    {"vehicle_ticks", c.ticks},
                    {"share", total.ticks > 0 ? json(static_cast<double>(c.ticks) / static_cast<double>(total.ticks))
                                              : json(nullptr)},
                    {"vehicles", c.vehicles.size()},
                    {"fused_recall", recall(c.fused, c.ticks, fused.available)},
                    {"refined_recall", recall(c.refined, c.ticks, refined.available)}});
  }
  json ticks = json::object(), shares = json::object();
  for (const std::string& a : agents) {
    ticks[a] = per_agent[a];
    shares[a] = total.ticks > 0 ? json(static_cast<double>(per_agent[a]) / static_cast<double>(total.ticks)) : json(nullptr);
  }
  return {{"min_points", s.min_points},
          {"gate_m", s.gate_m},
          {"rows", std::move(rows)},
          {"total",
           {{"vehicle_ticks", total.ticks},
            {"vehicles", total.vehicles.size()},
            {"fused_recall", recall(total.fused, total.ticks, fused.available)},
            {"refined_recall", recall(total.refined, total.ticks, refined.available)}}},
          {"per_agent_ticks", std::move(ticks)},
          {"per_agent_share", std::move(shares)}};
}

// ----------------------------------------------------------------------------------------------
// Inter-vehicle distance of the followed CAV
// ----------------------------------------------------------------------------------------------

std::string reference_agent(const std::vector<AgentInfo>& agents) {
  std::vector<std::string> cavs;
  for (const AgentInfo& a : agents) {
    if (a.kind == "cav") cavs.push_back(a.id);
  }
  if (cavs.empty() || std::find(cavs.begin(), cavs.end(), "cav1") != cavs.end()) return "cav1";
  return cavs.front();
}

json distance_section(const ReportInputs& in, const Clock& clock, const std::optional<NamedTable>& fused_table,
                      const StageMatches& fused, const std::optional<NamedTable>& refined_table,
                      const StageMatches& refined) {
  const std::string ref = reference_agent(in.agents);
  std::vector<metrics::TruthAgentSample> ref_poses;
  if (in.truth_agents) {
    for (const auto& a : *in.truth_agents) {
      if (a.agent == ref) ref_poses.push_back(a);
    }
  }
  std::sort(ref_poses.begin(), ref_poses.end(), [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
  if (!in.truth_vehicles || ref_poses.empty()) {
    return note("truth_vehicles.csv or truth_agents.csv (with the reference CAV) missing: no inter-vehicle distance.");
  }
  const AgentInfo* follow = nullptr;
  AgentInfo assumed{"cav2", "cav", std::nullopt};
  for (const AgentInfo& a : in.agents) {
    if (a.kind == "cav" && a.id != ref) {
      follow = &a;
      break;
    }
  }
  if (follow == nullptr && ref != "cav2") follow = &assumed;
  if (follow == nullptr) return note("the manifest names no second CAV: no inter-vehicle distance.");
  std::optional<std::uint64_t> vehicle = follow->vehicle_id;
  if (!vehicle) {
    for (const auto& v : *in.truth_vehicles) {
      if (v.agent == follow->id) {
        vehicle = v.id;
        break;
      }
    }
  }
  std::map<TimestampNs, double> truth_d;
  if (vehicle) {
    for (const auto& v : *in.truth_vehicles) {
      if (v.id != *vehicle) continue;
      if (const auto p = metrics::truth_agent_pose_at(ref_poses, v.time_ns)) {
        truth_d[v.time_ns] = worldmodel::distance_sv(p->translation().x(), p->translation().y(), v.x_m, v.y_m);
      }
    }
  }
  if (truth_d.empty()) return note(follow->id + " is not in truth_vehicles.csv: no inter-vehicle distance.");
  json truth = json::array();
  for (const auto& [t, d] : truth_d) truth.push_back(json::array({clock.rel(t), r3(d)}));

  json stages = json::array();
  const auto stage = [&](const char* name, const std::optional<NamedTable>& table, const StageMatches& m) {
    if (!table || !m.available) return;
    json series = json::array(), errors = json::array();
    std::map<std::uint64_t, std::size_t> ids;
    bool any_recomputed = false;
    double sum = 0, sq = 0, worst = -1, worst_signed = 0, worst_t = 0;
    std::size_t n = 0;
    for (const auto& [key, match] : m.by_truth) {
      if (key.second != *vehicle) continue;
      const output::OutputRow& row = table->rows[match.track_row];
      double d = 0;
      bool recomputed = false;
      if (row.distance_sv) {
        d = *row.distance_sv;
      } else {
        const auto p = metrics::truth_agent_pose_at(ref_poses, row.time_ns);
        if (!p) continue;
        d = worldmodel::distance_sv(p->translation().x(), p->translation().y(), row.pos_x_sv_m, row.pos_y_sv_m);
        recomputed = any_recomputed = true;
      }
      ++ids[row.id];
      series.push_back(json::array({clock.rel(key.first), r3(d), std::to_string(row.id), recomputed}));
      const auto t = truth_d.find(key.first);
      if (t == truth_d.end()) continue;
      const double e = d - t->second;
      errors.push_back(json::array({clock.rel(key.first), r3(e)}));
      sum += e;
      sq += e * e;
      ++n;
      if (std::abs(e) > worst) {
        worst = std::abs(e);
        worst_signed = e;
        worst_t = clock.rel(key.first);
      }
    }
    if (series.empty()) return;
    std::vector<std::pair<std::uint64_t, std::size_t>> by_count(ids.begin(), ids.end());
    std::stable_sort(by_count.begin(), by_count.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    json track_ids = json::array();
    for (const auto& [id, count] : by_count) track_ids.push_back(json::array({std::to_string(id), count}));
    const double nn = static_cast<double>(n);
    stages.push_back({{"name", std::string(name) + " (" + table->name + ")"},
                      {"table", table->name},
                      {"series", std::move(series)},
                      {"errors", std::move(errors)},
                      {"max_abs_error_m", n > 0 ? json(worst) : json(nullptr)},
                      {"max_error_m", n > 0 ? json(r3(worst_signed)) : json(nullptr)},
                      {"max_at_t", n > 0 ? json(worst_t) : json(nullptr)},
                      {"rmse_m", n > 0 ? json(std::sqrt(sq / nn)) : json(nullptr)},
                      {"mean_error_m", n > 0 ? json(sum / nn) : json(nullptr)},
                      {"ticks", n},
                      {"track_ids", std::move(track_ids)},
                      {"recomputed", any_recomputed}});
  };
  stage("before post-processing", fused_table, fused);
  stage("after post-processing", refined_table, refined);
  if (stages.empty()) {
    return note("no track was matched to " + upper(follow->id) + " (eval's matching): the followed CAV was not tracked.");
  }
  return {{"reference_agent", ref},
          {"followed_agent", follow->id},
          {"vehicle_id", std::to_string(*vehicle)},
          {"truth", std::move(truth)},
          {"stages", std::move(stages)}};
}

// ----------------------------------------------------------------------------------------------
// ID-switch repair
// ----------------------------------------------------------------------------------------------

std::string id_text(const json& v) {
  if (v.is_number_unsigned() || v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (v.is_string()) return v.get<std::string>();
  return {};
}

/// Truth positions of one vehicle by tick, for distances at a row's time.
struct TruthTrack {
  std::map<TimestampNs, std::pair<double, double>> at;
  DurationNs half_tick = 50 * kNsPerMs;
  [[nodiscard]] std::optional<std::pair<double, double>> near(TimestampNs t) const {
    auto it = at.lower_bound(t - half_tick);
    if (it == at.end() || it->first > t + half_tick) return std::nullopt;
    return it->second;
  }
};

json repair_section(const ReportInputs& in, const ReportSettings& s, const Clock& clock, const StageMatches& refined) {
  if (!in.refined) return note("tracks_refined.csv missing: no ID-switch repair example.");
  if (in.postprocess.is_null()) return note("eval/postprocess.json missing: no ID-switch links to show.");
  const json* links_in = nullptr;
  if (in.postprocess.contains("linking") && in.postprocess["linking"].contains("links")) {
    links_in = &in.postprocess["linking"]["links"];
  }
  if (links_in == nullptr || !links_in->is_array() || links_in->empty()) {
    return note("the post-processing merged no tracks (no link in postprocess.json): no ID-switch repair to show.");
  }
  const std::vector<output::OutputRow>& rows = in.refined->rows;
  std::map<std::string, std::vector<std::size_t>> by_id;  // refined rows by output id, in time order
  for (std::size_t i = 0; i < rows.size(); ++i) by_id[std::to_string(rows[i].id)].push_back(i);
  for (auto& [id, idx] : by_id) {
    std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return rows[a].time_ns < rows[b].time_ns; });
  }

  json links = json::array();
  struct Candidate {
    const json* link;
    std::string old_id, new_id, id_after;
    double gap_s;
  };
  std::vector<Candidate> candidates;
  for (const json& l : *links_in) {
    if (!l.is_object()) continue;
    const std::string old_id = id_text(l.value("old_id", json())), new_id = id_text(l.value("new_id", json()));
    if (old_id.empty() || new_id.empty()) continue;
    const std::string after = id_text(l.value("id_after", json()));
    json row = {{"old_id", old_id}, {"new_id", new_id}, {"id_after", after.empty() ? json(nullptr) : json(after)}};
    for (const char* k : {"kind", "gap_s", "filled_rows", "theta", "theta_downtrack", "theta_speed", "theta_box",
                          "implied_speed_mps", "cost", "margin"}) {
      row[k] = l.value(k, json());
    }
    links.push_back(std::move(row));
    if (l.value("filled_rows", 0) > 0 && !after.empty() && l.contains("forward") && l.contains("backward")) {
      candidates.push_back({&l, old_id, new_id, after, l.value("gap_s", 0.0)});
    }
  }
  json out = {{"links", links}};
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.gap_s > b.gap_s; });
  const Candidate* chosen = nullptr;
  std::vector<std::size_t> old_ref, new_ref, merged;
  for (const Candidate& c : candidates) {
    const auto it = by_id.find(c.id_after);
    if (it == by_id.end()) continue;
    old_ref.clear();
    new_ref.clear();
    for (const std::size_t i : it->second) {
      const std::string from = extra_text(rows[i], postprocess::kMergedFromColumn);
      if (from == c.old_id) old_ref.push_back(i);
      if (from == c.new_id) new_ref.push_back(i);
    }
    if (!old_ref.empty() && !new_ref.empty()) {
      chosen = &c;
      merged = it->second;
      break;
    }
  }
  if (chosen == nullptr) {
    out["example"] = note("no filled link whose merged trajectory in tracks_refined.csv carries both pieces.");
    return out;
  }
  const output::OutputRow& end = rows[old_ref.back()];
  const output::OutputRow& start = rows[new_ref.front()];
  const TimestampNs window = static_cast<TimestampNs>(s.window_s * 1e9);
  const TimestampNs lo = end.time_ns - window, hi = start.time_ns + window;

  // The true vehicle: the truth id eval matched to the pieces' rows most often.
  std::map<std::uint64_t, std::size_t> votes;
  for (const auto* piece : {&old_ref, &new_ref}) {
    for (const std::size_t i : *piece) {
      if (const auto it = refined.truth_of_row.find(i); it != refined.truth_of_row.end()) ++votes[it->second];
    }
  }
  std::optional<std::uint64_t> true_id;
  std::size_t best = 0;
  for (const auto& [id, n] : votes) {
    if (n > best) {
      best = n;
      true_id = id;
    }
  }
  TruthTrack truth;
  truth.half_tick = static_cast<DurationNs>(in.tick_s * 0.5e9);
  json truth_rows = json::array();
  if (true_id && in.truth) {
    for (const auto& g : *in.truth) {
      if (g.id != *true_id || g.time_ns < lo || g.time_ns > hi) continue;
      truth.at[g.time_ns] = {g.x_m, g.y_m};
    }
    for (const auto& [t, p] : truth.at) truth_rows.push_back(txy(clock, t, p.first, p.second));
  }
  const auto error_of = [&](const output::OutputRow& r) -> std::optional<double> {
    const auto p = truth.near(r.time_ns);
    if (!p) return std::nullopt;
    return std::hypot(r.pos_x_sv_m - p->first, r.pos_y_sv_m - p->second);
  };
  const auto layer = [&](const std::vector<const output::OutputRow*>& layer_rows, json& errors) {
    json pts = json::array();
    for (const output::OutputRow* r : layer_rows) {
      pts.push_back(txy(clock, r->time_ns, r->pos_x_sv_m, r->pos_y_sv_m));
      if (const auto e = error_of(*r)) errors.push_back(json::array({clock.rel(r->time_ns), r3(*e)}));
    }
    return pts;
  };
  std::vector<const output::OutputRow*> raw_old, raw_new, filled, after;
  if (in.fused) {
    for (const output::OutputRow& r : in.fused->rows) {
      const std::string id = std::to_string(r.id);
      if (id == chosen->old_id && r.time_ns >= lo) raw_old.push_back(&r);
      if (id == chosen->new_id && r.time_ns <= hi) raw_new.push_back(&r);
    }
    const auto by_time = [](const output::OutputRow* a, const output::OutputRow* b) { return a->time_ns < b->time_ns; };
    std::stable_sort(raw_old.begin(), raw_old.end(), by_time);
    std::stable_sort(raw_new.begin(), raw_new.end(), by_time);
  }
  for (const std::size_t i : merged) {
    const output::OutputRow& r = rows[i];
    const bool reconstructed = extra_flag(r, postprocess::kReconstructedColumn);
    if (reconstructed && r.time_ns > end.time_ns && r.time_ns < start.time_ns) filled.push_back(&r);
    if (!reconstructed && r.time_ns >= lo && r.time_ns <= hi) after.push_back(&r);
  }
  json errors = {{"old", json::array()}, {"new", json::array()}, {"after", json::array()}, {"filled", json::array()}};
  json ex = {{"old_id", chosen->old_id},
             {"new_id", chosen->new_id},
             {"id_after", chosen->id_after},
             {"gap_s", r3(to_seconds(start.time_ns - end.time_ns))},
             {"filled_rows", filled.size()},
             {"theta", chosen->link->value("theta", json())},
             {"kind", chosen->link->value("kind", json())},
             {"end", {{"t", clock.rel(end.time_ns)}, {"x", r3(end.pos_x_sv_m)}, {"y", r3(end.pos_y_sv_m)},
                      {"heading_deg", r3(end.heading_sv_m_deg)}}},
             {"start", {{"t", clock.rel(start.time_ns)}, {"x", r3(start.pos_x_sv_m)}, {"y", r3(start.pos_y_sv_m)},
                        {"heading_deg", r3(start.heading_sv_m_deg)}}},
             {"true_id", true_id ? json(std::to_string(*true_id)) : json(nullptr)},
             {"truth", std::move(truth_rows)}};
  ex["old_piece"] = layer(raw_old, errors["old"]);
  ex["new_piece"] = layer(raw_new, errors["new"]);
  ex["filled"] = layer(filled, errors["filled"]);
  ex["after"] = layer(after, errors["after"]);
  // Post-processing's own predictions (postprocess.json, epoch seconds).
  const auto predictions = [&](const json& list) {
    json pts = json::array();
    for (const json& p : list) {
      if (p.is_array() && p.size() == 3) pts.push_back(json::array({clock.rel_s(p[0].get<double>()), r3(p[1]), r3(p[2])}));
    }
    return pts;
  };
  ex["forward"] = predictions((*chosen->link)["forward"]);
  ex["backward"] = predictions((*chosen->link)["backward"]);
  double max_e = -1, sq = 0;
  for (const json& e : errors["filled"]) {
    const double v = e[1].get<double>();
    max_e = std::max(max_e, v);
    sq += v * v;
  }
  const std::size_t nf = errors["filled"].size();
  ex["filled_max_error_m"] = nf > 0 ? json(max_e) : json(nullptr);
  ex["filled_rmse_m"] = nf > 0 ? json(std::sqrt(sq / static_cast<double>(nf))) : json(nullptr);
  // How far the two predictions disagree inside the gap (the fusion weights hide it at the ends).
  double disagreement = -1;
  for (std::size_t k = 0; k < ex["forward"].size() && k < ex["backward"].size(); ++k) {
    const json& f = ex["forward"][k];
    const json& b = ex["backward"][k];
    disagreement = std::max(disagreement, std::hypot(f[1].get<double>() - b[1].get<double>(),
                                                     f[2].get<double>() - b[2].get<double>()));
  }
  ex["prediction_disagreement_max_m"] = disagreement >= 0 ? json(r3(disagreement)) : json(nullptr);
  ex["errors"] = std::move(errors);
  out["example"] = std::move(ex);
  return out;
}

// ----------------------------------------------------------------------------------------------
// Tables on another clock than the truth
// ----------------------------------------------------------------------------------------------

json clock_warnings(const ReportInputs& in) {
  json out = json::array();
  if (!in.truth || in.truth->empty()) return out;
  const auto [lo_it, hi_it] = std::minmax_element(in.truth->begin(), in.truth->end(),
                                                  [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
  const double lo = to_seconds(lo_it->time_ns), hi = to_seconds(hi_it->time_ns);
  const auto check = [&](const std::string& name, const std::vector<TimestampNs>& times) {
    if (times.empty()) return;
    std::size_t inside = 0;
    for (const TimestampNs t : times) inside += to_seconds(t) >= lo - 0.5 && to_seconds(t) <= hi + 0.5 ? 1 : 0;
    if (2 * inside >= times.size()) return;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "%s: %zu of %zu rows are stamped outside the truth's time span (%.1f to %.1f s since the epoch; "
                  "first row at %.1f s): a different clock (live instead of data clock?), so comparisons with the "
                  "truth are empty or wrong.",
                  name.c_str(), times.size() - inside, times.size(), lo, hi, to_seconds(times.front()));
    out.push_back(buf);
  };
  const auto table_times = [](const std::optional<NamedTable>& t) {
    std::vector<TimestampNs> v;
    if (t) {
      for (const auto& r : t->rows) v.push_back(r.time_ns);
    }
    return v;
  };
  if (in.fused) check(in.fused->name, table_times(in.fused));
  if (in.refined) check(in.refined->name, table_times(in.refined));
  if (in.detections) {
    std::vector<TimestampNs> v;
    for (const auto& d : *in.detections) v.push_back(d.time_ns);
    check("detections.csv", v);
  }
  return out;
}

}  // namespace

nlohmann::json report_data(const ReportInputs& in, const ReportSettings& s) {
  Clock clock;
  if (in.start_ns) {
    clock.t0 = *in.start_ns;
  } else {
    TimestampNs t0 = std::numeric_limits<TimestampNs>::max();
    if (in.truth) {
      for (const auto& g : *in.truth) t0 = std::min(t0, g.time_ns);
    }
    if (in.fused) {
      for (const auto& r : in.fused->rows) t0 = std::min(t0, r.time_ns);
    }
    clock.t0 = t0 == std::numeric_limits<TimestampNs>::max() ? 0 : t0;
  }
  std::vector<metrics::GroundTruthRow> truth = in.truth.value_or(std::vector<metrics::GroundTruthRow>{});
  metrics::mark_sparse_truth_dont_care(truth, s.min_points);
  const StageMatches fused = in.truth ? match(truth, in.fused, s) : StageMatches{};
  const StageMatches refined = in.truth ? match(truth, in.refined, s) : StageMatches{};

  json off_road = json::object();
  off_road["tracks"] = in.fused ? off_road_tracks(*in.fused, in.world) : note("tracks.csv missing.");
  off_road["detections"] = !in.detections    ? note("detections.csv missing.")
                           : in.world == nullptr ? note("no map: detections cannot be tested against the road.")
                                                 : off_road_detections(*in.detections, *in.world);
  return {{"schema", 1},
          {"t0_s", to_seconds(clock.t0)},
          {"tick_s", in.tick_s},
          {"warnings", clock_warnings(in)},
          {"map", map_section(in)},
          {"off_road", std::move(off_road)},
          {"coverage", in.truth ? coverage_section(in, s, fused, refined) : note("truth_vehicles.csv missing: no coverage analysis.")},
          {"distance", in.truth ? distance_section(in, clock, in.fused, fused, in.refined, refined)
                                : note("truth_vehicles.csv missing: no inter-vehicle distance.")},
          {"repair", repair_section(in, s, clock, refined)}};
}

}  // namespace cooptraj::report
