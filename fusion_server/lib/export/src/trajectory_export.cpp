// NGSIM and highD exports of the output table (see trajectory_export.hpp).

#include "cooptraj/export/trajectory_export.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <limits>
#include <map>
#include <ostream>
#include <set>
#include <sstream>
#include <unordered_map>


namespace cooptraj::trajexport {

namespace {

constexpr double kFeetPerMetre = 1.0 / 0.3048;
constexpr double kDegToRad = 0.017453292519943295;

bool is_vehicle(ObjectClass c) {
  return c == ObjectClass::kCar || c == ObjectClass::kTruck || c == ObjectClass::kUnknown;
}

/// Speed along and across a lane of direction `lane_heading` (across: positive right).
void split_velocity(const output::OutputRow& r, double lane_heading, LanePosition& p) {
  const double c = std::cos(lane_heading);
  const double s = std::sin(lane_heading);
  p.v_long_mps = r.vel_x_sv_m * c + r.vel_y_sv_m * s;
  p.v_lat_mps = r.vel_x_sv_m * s - r.vel_y_sv_m * c;
}

/// The points of a lanelet bound in the lanelet's driving direction.
std::vector<Eigen::Vector2d> bound(const worldmodel::LaneletMap& map, std::size_t line, bool inverted) {
  std::vector<Eigen::Vector2d> out;
  for (const std::size_t i : map.line_strings[line].points) out.emplace_back(map.points[i].x_m, map.points[i].y_m);
  if (inverted) std::reverse(out.begin(), out.end());
  return out;
}

/// Signed distance of p from a polyline: positive when p lies right of it (looking along it).
double signed_distance_right(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  double sign = 1.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d ab = line[i + 1] - line[i];
    const double len2 = ab.squaredNorm();
    if (len2 <= 0) continue;
    const double u = std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0);
    const Eigen::Vector2d foot = line[i] + u * ab;
    const double d = (p - foot).norm();
    if (d < best) {
      best = d;
      const double cross = ab.x() * (p - line[i]).y() - ab.y() * (p - line[i]).x();
      sign = cross > 0 ? -1.0 : 1.0;
    }
  }
  return std::isfinite(best) ? sign * best : 0.0;
}

/// The leftmost same-direction road lanelet reached by stepping left from `index`.
std::size_t leftmost(const worldmodel::WorldModel& model, std::size_t index) {
  for (int guard = 0; guard < 64; ++guard) {
    const std::optional<std::uint32_t> left = model.left_neighbour(index);
    if (!left || !model.is_road(*left)) break;
    index = *left;
  }
  return index;
}

/// Lateral distance of points from the left edge of the leftmost same-direction
/// road lanelet (positive right), with each edge's polyline built once.
class LeftEdges {
 public:
  explicit LeftEdges(const worldmodel::WorldModel& model) : model_(model) {}
  double lateral(std::size_t lanelet_index, const Eigen::Vector2d& p) {
    const std::size_t edge = leftmost(model_, lanelet_index);
    auto it = lines_.find(edge);
    if (it == lines_.end()) {
      const worldmodel::Lanelet& l = model_.map().lanelets[edge];
      it = lines_.emplace(edge, bound(model_.map(), l.left, l.left_inverted)).first;
    }
    return signed_distance_right(it->second, p);
  }

 private:
  const worldmodel::WorldModel& model_;
  std::unordered_map<std::size_t, std::vector<Eigen::Vector2d>> lines_;
};

/// Lane chain of every lanelet and the chain s where the lanelet starts.
struct ChainTable {
  std::vector<std::int64_t> chain_of;
  std::vector<double> start_s;
  std::vector<double> chain_length;
};

ChainTable chain_table(const worldmodel::WorldModel& model) {
  ChainTable t;
  const std::size_t n = model.map().lanelets.size();
  t.chain_of.assign(n, -1);
  t.start_s.assign(n, 0.0);
  const auto& chains = model.lane_chains();
  t.chain_length.assign(chains.size(), 0.0);
  for (std::size_t c = 0; c < chains.size(); ++c) {
    double s = 0;
    for (const std::uint32_t l : chains[c]) {
      t.chain_of[l] = static_cast<std::int64_t>(c);
      t.start_s[l] = s;
      s += model.lanelet_length_m(l);
    }
    t.chain_length[c] = s;
  }
  return t;
}

std::string fixed(double value, int decimals) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(decimals) << (std::abs(value) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : value);
  return out.str();
}

/// Rows of vehicles by id, each in time order (indices into rows).
std::map<std::uint64_t, std::vector<std::size_t>> rows_by_vehicle(const std::vector<output::OutputRow>& rows,
                                                                  const std::vector<LanePosition>& positions) {
  std::map<std::uint64_t, std::vector<std::size_t>> by_id;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (positions[i].valid) by_id[rows[i].id].push_back(i);
  }
  for (auto& [id, list] : by_id) {
    std::stable_sort(list.begin(), list.end(), [&](std::size_t a, std::size_t b) { return rows[a].time_ns < rows[b].time_ns; });
  }
  return by_id;
}

ExportSummary count_left_out(const std::vector<output::OutputRow>& rows, const std::vector<LanePosition>& positions) {
  ExportSummary s;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!is_vehicle(rows[i].object_class)) {
      ++s.not_vehicles;
    } else if (!positions[i].valid) {
      ++s.off_lanes;
    }
  }
  return s;
}

}  // namespace

std::vector<LanePosition> lane_positions_from_table(const std::vector<output::OutputRow>& rows,
                                                    const ExportConfig& config) {
  std::vector<LanePosition> out(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const output::OutputRow& r = rows[i];
    LanePosition& p = out[i];
    if (!is_vehicle(r.object_class) || !r.lane_id_sv || !r.pos_x_sv_f || !r.pos_y_sv_f || *r.lane_id_sv < 1) continue;
    p.valid = true;
    p.lane_id = *r.lane_id_sv;
    p.chain = p.lane_id;
    p.s_m = *r.pos_x_sv_f;
    if (p.lane_id > 1) p.left_chain = p.lane_id - 1;
    if (!r.total_lanes || p.lane_id < *r.total_lanes) p.right_chain = p.lane_id + 1;
    p.s_left_m = p.s_right_m = p.s_m;
    p.lateral_m = (p.lane_id - 0.5) * config.lane_width_m + *r.pos_y_sv_f;
    // The table has no lane direction: the heading of the vehicle stands in (speed all along the lane).
    p.lane_heading_rad = r.heading_sv_m_deg * kDegToRad;
    split_velocity(r, p.lane_heading_rad, p);
  }
  return out;
}

std::vector<LanePosition> lane_positions_from_map(const std::vector<output::OutputRow>& rows,
                                                  const worldmodel::WorldModel& model) {
  const ChainTable chains = chain_table(model);
  LeftEdges edges(model);
  std::vector<LanePosition> out(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const output::OutputRow& r = rows[i];
    LanePosition& p = out[i];
    if (!is_vehicle(r.object_class)) continue;
    const worldmodel::LaneQuery q = model.query(r.pos_x_sv_m, r.pos_y_sv_m, r.heading_sv_m_deg * kDegToRad);
    if (!q.inside || q.lanelet_id == worldmodel::kInvalidId || !std::isfinite(q.s_m)) continue;
    const std::size_t index = q.lanelet_index;
    p.valid = true;
    p.chain = chains.chain_of[index];
    p.s_m = q.s_m;
    p.chain_length_m = p.chain >= 0 ? chains.chain_length[static_cast<std::size_t>(p.chain)] : 0.0;
    p.lane_id = q.lane_id;
    p.lane_heading_rad = q.lanelet_heading_rad;
    split_velocity(r, p.lane_heading_rad, p);
    const auto neighbour = [&](std::optional<std::uint32_t> n, std::optional<std::int64_t>& chain, double& s) {
      if (!n || !model.is_road(*n) || chains.chain_of[*n] < 0) return;
      chain = chains.chain_of[*n];
      s = chains.start_s[*n] + model.frenet_in_lanelet(*n, r.pos_x_sv_m, r.pos_y_sv_m).s_m;
    };
    neighbour(model.left_neighbour(index), p.left_chain, p.s_left_m);
    neighbour(model.right_neighbour(index), p.right_chain, p.s_right_m);
    p.lateral_m = edges.lateral(index, {r.pos_x_sv_m, r.pos_y_sv_m});
  }
  return out;
}

std::vector<double> lane_markings_at(const worldmodel::WorldModel& model, double x_m, double y_m, double heading_rad) {
  const worldmodel::LaneQuery q = model.query(x_m, y_m, heading_rad);
  if (!q.inside || q.lanelet_id == worldmodel::kInvalidId) return {};
  std::size_t index = leftmost(model, q.lanelet_index);
  const Eigen::Vector2d p(x_m, y_m);
  const double lateral = LeftEdges(model).lateral(index, p);
  std::vector<double> markings = {0.0};
  for (int guard = 0; guard < 64; ++guard) {
    const worldmodel::Lanelet& l = model.map().lanelets[index];
    markings.push_back(lateral - signed_distance_right(bound(model.map(), l.right, l.right_inverted), p));
    const std::optional<std::uint32_t> right = model.right_neighbour(index);
    if (!right || !model.is_road(*right)) break;
    index = *right;
  }
  return markings;
}

Frames number_frames(const std::vector<output::OutputRow>& rows) {
  Frames f;
  std::set<TimestampNs> times;
  for (const output::OutputRow& r : rows) times.insert(r.time_ns);
  f.period_ns = 100'000'000;
  if (times.empty()) return f;
  f.start_ns = *times.begin();
  std::vector<TimestampNs> steps;
  for (auto it = std::next(times.begin()); it != times.end(); ++it) steps.push_back(*it - *std::prev(it));
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2), steps.end());
    f.period_ns = std::max<TimestampNs>(1, steps[steps.size() / 2]);
  }
  f.frame.reserve(rows.size());
  for (const output::OutputRow& r : rows) {
    f.frame.push_back(1 + static_cast<int>(std::llround(static_cast<double>(r.time_ns - f.start_ns) /
                                                          static_cast<double>(f.period_ns))));
  }
  return f;
}

std::vector<Relations> car_following(const std::vector<output::OutputRow>& rows,
                                     const std::vector<LanePosition>& positions, const Frames& frames,
                                     const ExportConfig& config) {
  std::vector<Relations> out(rows.size());
  // Per frame, per chain: the rows on it, sorted by s.
  std::map<int, std::unordered_map<std::int64_t, std::vector<std::size_t>>> by_frame;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (positions[i].valid) by_frame[frames.frame[i]][positions[i].chain].push_back(i);
  }
  for (auto& [frame, chains] : by_frame) {
    for (auto& [chain, list] : chains) {
      std::sort(list.begin(), list.end(), [&](std::size_t a, std::size_t b) { return positions[a].s_m < positions[b].s_m; });
    }
    const auto length = [&](std::size_t i) { return rows[i].dim_x_sv; };
    // Nearest ahead (dir > 0) or behind on `chain` from s, not overlapping the ego when `skip_alongside`.
    const auto nearest = [&](std::int64_t chain, double s, std::size_t ego, int dir,
                             bool skip_alongside) -> std::optional<std::size_t> {
      const auto it = chains.find(chain);
      if (it == chains.end()) return std::nullopt;
      std::optional<std::size_t> best;
      double best_ds = std::numeric_limits<double>::infinity();
      for (const std::size_t j : it->second) {
        if (j == ego || rows[j].id == rows[ego].id) continue;
        const double ds = (positions[j].s_m - s) * dir;
        if (ds <= 0 || ds > config.max_gap_m) continue;
        if (skip_alongside && ds < 0.5 * (length(j) + length(ego))) continue;
        if (ds < best_ds) {
          best_ds = ds;
          best = j;
        }
      }
      return best;
    };
    const auto alongside = [&](std::int64_t chain, double s, std::size_t ego) -> std::optional<std::size_t> {
      const auto it = chains.find(chain);
      if (it == chains.end()) return std::nullopt;
      std::optional<std::size_t> best;
      double best_ds = std::numeric_limits<double>::infinity();
      for (const std::size_t j : it->second) {
        const double ds = std::abs(positions[j].s_m - s);
        if (rows[j].id != rows[ego].id && ds < 0.5 * (length(j) + length(ego)) && ds < best_ds) {
          best_ds = ds;
          best = j;
        }
      }
      return best;
    };
    const auto id_of = [&](const std::optional<std::size_t>& j) { return j ? rows[*j].id : std::uint64_t{0}; };
    for (const auto& [chain, list] : chains) {
      for (const std::size_t e : list) {
        const LanePosition& pe = positions[e];
        Relations& r = out[e];
        const std::optional<std::size_t> ahead = nearest(chain, pe.s_m, e, +1, false);
        r.preceding = id_of(ahead);
        r.following = id_of(nearest(chain, pe.s_m, e, -1, false));
        if (pe.left_chain) {
          r.left_alongside = id_of(alongside(*pe.left_chain, pe.s_left_m, e));
          r.left_preceding = id_of(nearest(*pe.left_chain, pe.s_left_m, e, +1, true));
          r.left_following = id_of(nearest(*pe.left_chain, pe.s_left_m, e, -1, true));
        }
        if (pe.right_chain) {
          r.right_alongside = id_of(alongside(*pe.right_chain, pe.s_right_m, e));
          r.right_preceding = id_of(nearest(*pe.right_chain, pe.s_right_m, e, +1, true));
          r.right_following = id_of(nearest(*pe.right_chain, pe.s_right_m, e, -1, true));
        }
        if (!ahead) continue;
        const LanePosition& pp = positions[*ahead];
        const double ds = pp.s_m - pe.s_m;
        r.dhw_m = std::max(0.0, ds - 0.5 * (length(*ahead) + length(e)));
        r.space_headway_m = ds + 0.5 * (length(*ahead) - length(e));
        r.preceding_v_mps = pp.v_long_mps;
        r.thw_s = pe.v_long_mps > 0 ? r.dhw_m / pe.v_long_mps : 0.0;
        r.time_headway_s = pe.v_long_mps > 0 ? r.space_headway_m / pe.v_long_mps : 9999.99;
        r.ttc_s = pe.v_long_mps > pp.v_long_mps ? r.dhw_m / (pe.v_long_mps - pp.v_long_mps) : 0.0;
      }
    }
  }
  return out;
}

ExportSummary write_ngsim(std::ostream& out, const std::vector<output::OutputRow>& rows,
                          const std::vector<LanePosition>& positions, const std::vector<Relations>& relations,
                          const Frames& frames, const ExportConfig& config) {
  ExportSummary summary = count_left_out(rows, positions);
  const double k = config.ngsim_units == ExportConfig::Units::kFeet ? kFeetPerMetre : 1.0;
  out << "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,"
         "v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Headway,Time_Headway\n";
  for (const auto& [id, list] : rows_by_vehicle(rows, positions)) {
    ++summary.vehicles;
    for (const std::size_t i : list) {
      const output::OutputRow& r = rows[i];
      const LanePosition& p = positions[i];
      const Relations& rel = relations[i];
      // NGSIM places a vehicle by its front centre.
      const double heading = r.heading_sv_m_deg * kDegToRad;
      const double front_x = r.pos_x_sv_m + 0.5 * r.dim_x_sv * std::cos(heading);
      const double front_y = r.pos_y_sv_m + 0.5 * r.dim_x_sv * std::sin(heading);
      const int v_class = r.object_class == ObjectClass::kTruck ? 3 : 2;
      out << id << ',' << frames.frame[i] << ',' << list.size() << ',' << r.time_ns / 1'000'000 << ','
          << fixed(p.lateral_m * k, 3) << ',' << fixed((p.s_m + 0.5 * r.dim_x_sv) * k, 3) << ',' << fixed(front_x * k, 3)
          << ',' << fixed(front_y * k, 3) << ',' << fixed(r.dim_x_sv * k, 2) << ',' << fixed(r.dim_y_sv * k, 2) << ','
          << v_class << ',' << fixed(p.v_long_mps * k, 2) << ',' << fixed(r.acc_sv.value_or(0.0) * k, 2) << ','
          << p.lane_id << ',' << rel.preceding << ',' << rel.following << ','
          << fixed(rel.preceding ? rel.space_headway_m * k : 0.0, 2) << ','
          << fixed(rel.preceding ? rel.time_headway_s : 0.0, 2) << '\n';
      ++summary.rows;
      summary.with_preceding += rel.preceding ? 1 : 0;
    }
  }
  return summary;
}

ExportSummary write_highd(std::ostream& recording_meta, std::ostream& tracks_meta, std::ostream& tracks,
                          const std::vector<output::OutputRow>& rows, const std::vector<LanePosition>& positions,
                          const std::vector<Relations>& relations, const Frames& frames,
                          const std::vector<double>& lane_markings_m, const ExportConfig& config) {
  ExportSummary summary = count_left_out(rows, positions);
  const auto by_vehicle = rows_by_vehicle(rows, positions);
  const double dt = static_cast<double>(frames.period_ns) * 1e-9;
  tracks << "frame,id,x,y,width,height,xVelocity,yVelocity,xAcceleration,yAcceleration,frontSightDistance,"
            "backSightDistance,dhw,thw,ttc,precedingXVelocity,precedingId,followingId,leftPrecedingId,"
            "leftAlongsideId,leftFollowingId,rightPrecedingId,rightAlongsideId,rightFollowingId,laneId\n";
  tracks_meta << "id,width,height,initialFrame,finalFrame,numFrames,class,drivingDirection,traveledDistance,"
                 "minXVelocity,maxXVelocity,meanXVelocity,minDHW,minTHW,minTTC,numLaneChanges\n";
  // tracks.csv is ordered by frame, then id.
  std::vector<std::size_t> order;
  for (const auto& [id, list] : by_vehicle) order.insert(order.end(), list.begin(), list.end());
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return frames.frame[a] != frames.frame[b] ? frames.frame[a] < frames.frame[b] : rows[a].id < rows[b].id;
  });
  // Lateral acceleration from the lateral speed of the same vehicle one row before and after.
  std::unordered_map<std::size_t, double> lateral_acc;
  for (const auto& [id, list] : by_vehicle) {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::size_t a = list[k == 0 ? 0 : k - 1];
      const std::size_t b = list[std::min(k + 1, list.size() - 1)];
      const double span = static_cast<double>(rows[b].time_ns - rows[a].time_ns) * 1e-9;
      lateral_acc[list[k]] = span > 0 ? (positions[b].v_lat_mps - positions[a].v_lat_mps) / span : 0.0;
    }
  }
  for (const std::size_t i : order) {
    const output::OutputRow& r = rows[i];
    const LanePosition& p = positions[i];
    const Relations& rel = relations[i];
    // highD's box: upper-left corner (rear left along the lane), width = length along x, height = across.
    tracks << frames.frame[i] << ',' << r.id << ',' << fixed(p.s_m - 0.5 * r.dim_x_sv, 2) << ','
           << fixed(p.lateral_m - 0.5 * r.dim_y_sv, 2) << ',' << fixed(r.dim_x_sv, 2) << ',' << fixed(r.dim_y_sv, 2)
           << ',' << fixed(p.v_long_mps, 2) << ',' << fixed(p.v_lat_mps, 2) << ',' << fixed(r.acc_sv.value_or(0.0), 2)
           << ',' << fixed(lateral_acc[i], 2) << ','
           << fixed(p.chain_length_m > 0 ? std::max(0.0, p.chain_length_m - p.s_m) : 0.0, 2) << ','
           << fixed(std::max(0.0, p.s_m), 2) << ',' << fixed(rel.dhw_m, 2) << ',' << fixed(rel.thw_s, 2) << ','
           << fixed(rel.ttc_s, 2) << ',' << fixed(rel.preceding_v_mps, 2) << ',' << rel.preceding << ','
           << rel.following << ',' << rel.left_preceding << ',' << rel.left_alongside << ',' << rel.left_following
           << ',' << rel.right_preceding << ',' << rel.right_alongside << ',' << rel.right_following << ','
           << p.lane_id << '\n';
    ++summary.rows;
    summary.with_preceding += rel.preceding ? 1 : 0;
  }
  double driven_distance = 0, driven_time = 0;
  std::size_t cars = 0, trucks = 0;
  for (const auto& [id, list] : by_vehicle) {
    ++summary.vehicles;
    double width = 0, height = 0, travelled = 0, v_min = std::numeric_limits<double>::infinity(), v_max = 0, v_sum = 0;
    double min_dhw = 0, min_thw = 0, min_ttc = 0;
    int lane_changes = 0;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const std::size_t i = list[k];
      width += rows[i].dim_x_sv / static_cast<double>(list.size());
      height += rows[i].dim_y_sv / static_cast<double>(list.size());
      v_min = std::min(v_min, positions[i].v_long_mps);
      v_max = std::max(v_max, positions[i].v_long_mps);
      v_sum += positions[i].v_long_mps;
      const auto smallest_positive = [](double current, double value) {
        return value > 0 && (current <= 0 || value < current) ? value : current;
      };
      min_dhw = smallest_positive(min_dhw, relations[i].dhw_m);
      min_thw = smallest_positive(min_thw, relations[i].thw_s);
      min_ttc = smallest_positive(min_ttc, relations[i].ttc_s);
      if (k > 0) {
        const output::OutputRow& a = rows[list[k - 1]];
        travelled += std::hypot(rows[i].pos_x_sv_m - a.pos_x_sv_m, rows[i].pos_y_sv_m - a.pos_y_sv_m);
        lane_changes += positions[i].lane_id != positions[list[k - 1]].lane_id ? 1 : 0;
      }
    }
    const bool truck = rows[list.front()].object_class == ObjectClass::kTruck;
    (truck ? trucks : cars) += 1;
    driven_distance += travelled;
    driven_time += static_cast<double>(rows[list.back()].time_ns - rows[list.front()].time_ns) * 1e-9 + dt;
    tracks_meta << id << ',' << fixed(width, 2) << ',' << fixed(height, 2) << ',' << frames.frame[list.front()] << ','
                << frames.frame[list.back()] << ',' << list.size() << ',' << (truck ? "Truck" : "Car") << ",2,"
                << fixed(travelled, 2) << ',' << fixed(v_min, 2) << ',' << fixed(v_max, 2) << ','
                << fixed(v_sum / static_cast<double>(list.size()), 2) << ',' << fixed(min_dhw, 2) << ','
                << fixed(min_thw, 2) << ',' << fixed(min_ttc, 2) << ',' << lane_changes << '\n';
  }
  // recordingMeta: the start as highD writes it (month "MM.YYYY", weekday, "HH:MM"), UTC.
  const std::time_t start = static_cast<std::time_t>(frames.start_ns / 1'000'000'000);
  std::tm utc{};
  gmtime_r(&start, &utc);
  char month[16], hhmm[8];
  std::strftime(month, sizeof month, "%m.%Y", &utc);
  std::strftime(hhmm, sizeof hhmm, "%H:%M", &utc);
  static const char* kWeekdays[] = {"Sunday", "Monday", "Tuesday", "Wednesday", "Thursday", "Friday", "Saturday"};
  int last_frame = 0;
  for (const int f : frames.frame) last_frame = std::max(last_frame, f);
  std::string markings;
  for (const double m : lane_markings_m) markings += (markings.empty() ? "" : ";") + fixed(m, 2);
  recording_meta << "id,frameRate,locationId,speedLimit,month,weekDay,startTime,duration,totalDrivenDistance,"
                    "totalDrivenTime,numVehicles,numCars,numTrucks,upperLaneMarkings,lowerLaneMarkings\n"
                 << config.recording_id << ',' << fixed(1.0 / dt, 2) << ",0,-1.00," << month << ','
                 << kWeekdays[utc.tm_wday] << ',' << hhmm << ',' << fixed(last_frame * dt, 2) << ','
                 << fixed(driven_distance, 2) << ',' << fixed(driven_time, 2) << ',' << by_vehicle.size() << ','
                 << cars << ',' << trucks << ",," << markings << '\n';
  return summary;
}

}  // namespace cooptraj::trajexport
