#include "cooptraj/metrics/track_eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/common/assignment.hpp"

namespace cooptraj::metrics {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

OrientedBox2D bev_box(const FrameObject& o) {
  return OrientedBox2D{o.x_m, o.y_m, o.length_m, o.width_m, o.heading_deg * kDegToRad};
}

std::uint64_t pair_key(std::size_t g, std::size_t t) {
  return (static_cast<std::uint64_t>(g) << 32) | static_cast<std::uint64_t>(t);
}

}  // namespace

double heading_difference_deg(double a_deg, double b_deg) {
  double d = std::fmod(a_deg - b_deg, 360.0);
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

MotAccumulator::MotAccumulator(const TrackEvalConfig& config) : config_(config) {
  std::sort(config_.range_bin_edges_m.begin(), config_.range_bin_edges_m.end());
  if (config_.range_bin_edges_m.empty()) config_.range_bin_edges_m.push_back(0.0);
  const std::size_t n = config_.range_bin_edges_m.size();
  for (std::size_t b = 0; b < n; ++b) {
    RangeBinMetrics bin;
    bin.min_m = config_.range_bin_edges_m[b];
    bin.max_m = b + 1 < n ? config_.range_bin_edges_m[b + 1] : std::numeric_limits<double>::infinity();
    counts_.range_bins.push_back(bin);
  }
  sq_pos_.assign(n + 1, 0.0);
  abs_pos_.assign(n + 1, 0.0);
  sq_speed_.assign(n + 1, 0.0);
  sq_heading_.assign(n + 1, 0.0);
  n_err_.assign(n + 1, 0);
}

std::size_t MotAccumulator::bin_of(double range_m) const {
  const auto& e = config_.range_bin_edges_m;
  // Ranges below the first edge go to the first bin.
  const auto it = std::upper_bound(e.begin(), e.end(), range_m);
  return it == e.begin() ? 0 : static_cast<std::size_t>(it - e.begin()) - 1;
}

void MotAccumulator::add_frame(std::span<const FrameObject> gt, std::span<const FrameObject> hyp,
                               std::span<const double> gt_range_m, std::span<const double> hyp_range_m,
                               std::vector<std::pair<std::size_t, std::size_t>>* matched) {
  const std::size_t ng = gt.size(), nh = hyp.size();
  const auto g_range = [&](std::size_t i) { return i < gt_range_m.size() ? gt_range_m[i] : 0.0; };
  const auto h_range = [&](std::size_t j) { return j < hyp_range_m.size() ? hyp_range_m[j] : 0.0; };
  const bool limit = config_.max_range_m > 0.0;
  ++counts_.frames;

  // Gated cost and HOTA similarity of every pair.
  std::vector<double> cost(ng * nh, kAssignmentForbidden), similarity(ng * nh, 0.0);
  for (std::size_t i = 0; i < ng; ++i) {
    for (std::size_t j = 0; j < nh; ++j) {
      if (config_.match == MatchMetric::kCenterDistance) {
        const double d = std::hypot(gt[i].x_m - hyp[j].x_m, gt[i].y_m - hyp[j].y_m);
        if (d <= config_.max_center_distance_m) cost[i * nh + j] = d;
        similarity[i * nh + j] =
            config_.max_center_distance_m > 0 ? std::max(0.0, 1.0 - d / config_.max_center_distance_m) : 0.0;
      } else {
        const double iou = iou_bev(bev_box(gt[i]), bev_box(hyp[j]));
        if (iou >= config_.min_bev_iou && iou > 0.0) cost[i * nh + j] = 1.0 - iou;
        similarity[i * nh + j] = iou;
      }
    }
  }

  // 1. Keep last matches that are still valid (CLEAR MOT).
  std::vector<int> gt_match(ng, -1);
  std::vector<char> hyp_taken(nh, 0);
  for (std::size_t i = 0; i < ng; ++i) {
    const auto it = last_match_.find(gt[i].id);
    if (it == last_match_.end()) continue;
    for (std::size_t j = 0; j < nh; ++j) {
      if (!hyp_taken[j] && hyp[j].id == it->second && std::isfinite(cost[i * nh + j])) {
        gt_match[i] = static_cast<int>(j);
        hyp_taken[j] = 1;
        break;
      }
    }
  }
  // 2. Hungarian on the rest.
  std::vector<std::size_t> rows, cols;
  for (std::size_t i = 0; i < ng; ++i) {
    if (gt_match[i] < 0) rows.push_back(i);
  }
  for (std::size_t j = 0; j < nh; ++j) {
    if (!hyp_taken[j]) cols.push_back(j);
  }
  if (!rows.empty() && !cols.empty()) {
    std::vector<double> sub(rows.size() * cols.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (std::size_t c = 0; c < cols.size(); ++c) sub[r * cols.size() + c] = cost[rows[r] * nh + cols[c]];
    }
    const std::vector<int> a = min_cost_assignment(sub, rows.size(), cols.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (a[r] < 0) continue;
      const std::size_t j = cols[static_cast<std::size_t>(a[r])];
      gt_match[rows[r]] = static_cast<int>(j);
      hyp_taken[j] = 1;
    }
  }

  if (matched != nullptr) {
    matched->clear();
    for (std::size_t i = 0; i < ng; ++i) {
      if (gt_match[i] >= 0) matched->emplace_back(i, static_cast<std::size_t>(gt_match[i]));
    }
  }

  // 3. Count.
  HotaFrame hf;
  std::vector<std::size_t> hota_gt, hota_hyp;
  std::vector<char> hyp_counted(nh, 0);
  const std::size_t overall = counts_.range_bins.size();
  for (std::size_t i = 0; i < ng; ++i) {
    const bool counted = !gt[i].dont_care && !(limit && g_range(i) > config_.max_range_m);
    const int jm = gt_match[i];
    const std::size_t b = bin_of(g_range(i));
    if (jm >= 0) {
      const auto j = static_cast<std::size_t>(jm);
      const auto last = last_match_.find(gt[i].id);
      if (counted && last != last_match_.end() && last->second != hyp[j].id) ++counts_.id_switches;
      last_match_[gt[i].id] = hyp[j].id;
      if (counted) {
        ++counts_.tp;
        ++counts_.range_bins[b].tp;
        hyp_counted[j] = 1;
        const double dx = hyp[j].x_m - gt[i].x_m, dy = hyp[j].y_m - gt[i].y_m;
        const double sq = dx * dx + dy * dy;
        const double ds = hyp[j].speed_mps - gt[i].speed_mps;
        const double dh = heading_difference_deg(hyp[j].heading_deg, gt[i].heading_deg);
        for (const std::size_t k : {b, overall}) {
          sq_pos_[k] += sq;
          abs_pos_[k] += std::sqrt(sq);
          sq_speed_[k] += ds * ds;
          sq_heading_[k] += dh * dh;
          ++n_err_[k];
        }
        motp_sum_ += config_.match == MatchMetric::kCenterDistance ? std::sqrt(sq) : 1.0 - cost[i * nh + j];
      } else {
        ++counts_.dont_care_gt;
        ++counts_.dont_care_tracker;
      }
    } else if (counted) {
      ++counts_.fn;
      ++counts_.range_bins[b].fn;
    } else {
      ++counts_.dont_care_gt;
    }
    if (counted) {
      ++counts_.gt_objects;
      ++counts_.range_bins[b].gt;
      histories_[gt[i].id].tracked.push_back(jm >= 0 ? 1 : 0);
      hota_gt.push_back(i);
    }
  }
  for (std::size_t j = 0; j < nh; ++j) {
    if (!hyp_taken[j]) {
      if (hyp[j].dont_care || (limit && h_range(j) > config_.max_range_m)) {
        ++counts_.dont_care_tracker;
        continue;
      }
      ++counts_.fp;
      ++counts_.range_bins[bin_of(h_range(j))].fp;
      hyp_counted[j] = 1;
    }
    if (hyp_counted[j]) {
      ++counts_.tracker_objects;
      tracker_ids_.insert(hyp[j].id);
      hota_hyp.push_back(j);
    }
  }
  for (const std::size_t i : hota_gt) hf.gt_ids.push_back(gt[i].id);
  for (const std::size_t j : hota_hyp) hf.hyp_ids.push_back(hyp[j].id);
  for (std::size_t a = 0; a < hota_gt.size(); ++a) {
    for (std::size_t b = 0; b < hota_hyp.size(); ++b) {
      const std::size_t k = hota_gt[a] * nh + hota_hyp[b];
      const bool gated = std::isfinite(cost[k]);
      if (similarity[k] > 0.0 || gated) {
        hf.pairs.push_back(PairEntry{static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b), similarity[k], gated});
      }
    }
  }
  hota_frames_.push_back(std::move(hf));
}

TrackEvalResult MotAccumulator::result() const {
  TrackEvalResult r = counts_;
  const auto d = [](std::int64_t v) { return static_cast<double>(v); };
  r.mota = r.gt_objects > 0 ? 1.0 - d(r.fn + r.fp + r.id_switches) / d(r.gt_objects)
                            : -std::numeric_limits<double>::infinity();
  r.motp = r.tp > 0 ? motp_sum_ / d(r.tp) : 0.0;
  r.recall = r.gt_objects > 0 ? d(r.tp) / d(r.gt_objects) : 0.0;
  r.precision = (r.tp + r.fp) > 0 ? d(r.tp) / d(r.tp + r.fp) : 0.0;
  r.tracker_trajectories = static_cast<std::int64_t>(tracker_ids_.size());
  for (const auto& [id, h] : histories_) {
    ++r.gt_trajectories;
    std::int64_t runs = 0, tracked = 0;
    for (std::size_t f = 0; f < h.tracked.size(); ++f) {
      if (h.tracked[f]) {
        ++tracked;
        if (f == 0 || !h.tracked[f - 1]) ++runs;
      }
    }
    r.fragmentations += std::max<std::int64_t>(0, runs - 1);
    const double ratio = d(tracked) / d(static_cast<std::int64_t>(h.tracked.size()));
    if (ratio > config_.mostly_tracked_ratio) {
      ++r.mostly_tracked;
    } else if (ratio < config_.mostly_lost_ratio) {
      ++r.mostly_lost;
    } else {
      ++r.partially_tracked;
    }
  }
  const auto errors = [&](std::size_t k) {
    ErrorStats e;
    e.count = n_err_[k];
    if (e.count > 0) {
      const double n = d(e.count);
      e.position_rmse_m = std::sqrt(sq_pos_[k] / n);
      e.position_mean_m = abs_pos_[k] / n;
      e.speed_rmse_mps = std::sqrt(sq_speed_[k] / n);
      e.heading_rmse_deg = std::sqrt(sq_heading_[k] / n);
    }
    return e;
  };
  r.errors = errors(r.range_bins.size());
  for (std::size_t b = 0; b < r.range_bins.size(); ++b) {
    RangeBinMetrics& bin = r.range_bins[b];
    bin.errors = errors(b);
    bin.recall = bin.gt > 0 ? d(bin.tp) / d(bin.gt) : 0.0;
    bin.precision = (bin.tp + bin.fp) > 0 ? d(bin.tp) / d(bin.tp + bin.fp) : 0.0;
  }

  // HOTA (TrackEval's algorithm on dense per-run id indices).
  std::unordered_map<std::uint64_t, std::size_t> gt_index, tr_index;
  std::vector<double> gt_count, tr_count;
  const auto index_of = [](std::unordered_map<std::uint64_t, std::size_t>& map, std::vector<double>& count,
                           std::uint64_t id) {
    const auto [it, inserted] = map.emplace(id, map.size());
    if (inserted) count.push_back(0.0);
    return it->second;
  };
  std::vector<std::vector<std::size_t>> fg(hota_frames_.size()), ft(hota_frames_.size());
  for (std::size_t f = 0; f < hota_frames_.size(); ++f) {
    for (const auto id : hota_frames_[f].gt_ids) {
      fg[f].push_back(index_of(gt_index, gt_count, id));
      gt_count[fg[f].back()] += 1.0;
    }
    for (const auto id : hota_frames_[f].hyp_ids) {
      ft[f].push_back(index_of(tr_index, tr_count, id));
      tr_count[ft[f].back()] += 1.0;
    }
  }
  std::unordered_map<std::uint64_t, double> potential;
  for (std::size_t f = 0; f < hota_frames_.size(); ++f) {
    const auto& pairs = hota_frames_[f].pairs;
    std::vector<double> row_sum(fg[f].size(), 0.0), col_sum(ft[f].size(), 0.0);
    for (const PairEntry& p : pairs) {
      row_sum[p.gt] += p.similarity;
      col_sum[p.hyp] += p.similarity;
    }
    for (const PairEntry& p : pairs) {
      const double v = p.similarity;
      const double denom = row_sum[p.gt] + col_sum[p.hyp] - v;
      if (v > 0.0 && denom > std::numeric_limits<double>::epsilon()) potential[pair_key(fg[f][p.gt], ft[f][p.hyp])] += v / denom;
    }
  }
  const auto global_alignment = [&](std::size_t g, std::size_t t) {
    const auto it = potential.find(pair_key(g, t));
    if (it == potential.end()) return 0.0;
    return it->second / (gt_count[g] + tr_count[t] - it->second);
  };
  constexpr int kAlphas = 19;
  std::vector<double> tp(kAlphas, 0), fn(kAlphas, 0), fp(kAlphas, 0), loc(kAlphas, 0);
  std::vector<std::unordered_map<std::uint64_t, double>> matches(kAlphas);
  const double eps = std::numeric_limits<double>::epsilon();
  for (std::size_t f = 0; f < hota_frames_.size(); ++f) {
    const std::size_t ng = fg[f].size(), nt = ft[f].size();
    std::vector<double> s(ng * nt, 0.0);
    for (const PairEntry& p : hota_frames_[f].pairs) s[p.gt * nt + p.hyp] = p.similarity;
    if (ng == 0 || nt == 0) {
      for (int a = 0; a < kAlphas; ++a) {
        fn[static_cast<std::size_t>(a)] += d(static_cast<std::int64_t>(ng));
        fp[static_cast<std::size_t>(a)] += d(static_cast<std::int64_t>(nt));
      }
      continue;
    }
    std::vector<double> neg_score(ng * nt);
    for (std::size_t i = 0; i < ng; ++i) {
      for (std::size_t j = 0; j < nt; ++j) neg_score[i * nt + j] = -global_alignment(fg[f][i], ft[f][j]) * s[i * nt + j];
    }
    const std::vector<int> a = min_cost_assignment(neg_score, ng, nt);
    for (int k = 0; k < kAlphas; ++k) {
      const auto ku = static_cast<std::size_t>(k);
      const double alpha = 0.05 * (k + 1);
      std::int64_t n = 0;
      for (std::size_t i = 0; i < ng; ++i) {
        if (a[i] < 0) continue;
        const auto j = static_cast<std::size_t>(a[i]);
        const double v = s[i * nt + j];
        if (v >= alpha - eps) {
          ++n;
          loc[ku] += v;
          matches[ku][pair_key(fg[f][i], ft[f][j])] += 1.0;
        }
      }
      tp[ku] += d(n);
      fn[ku] += d(static_cast<std::int64_t>(ng) - n);
      fp[ku] += d(static_cast<std::int64_t>(nt) - n);
    }
  }
  // IDF1: co-occurrence counts within the gate, then the best one-to-one id assignment.
  {
    std::unordered_map<std::uint64_t, double> together;
    for (std::size_t f = 0; f < hota_frames_.size(); ++f) {
      for (const PairEntry& p : hota_frames_[f].pairs) {
        if (p.within_gate) together[pair_key(fg[f][p.gt], ft[f][p.hyp])] += 1.0;
      }
    }
    // Solve each connected component of the co-occurrence graph on its own:
    // the assignment decomposes, and components are small even when a run
    // has thousands of ids.
    const std::size_t ng = gt_count.size();
    std::vector<std::size_t> parent(ng + tr_count.size());
    for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = k;
    const auto find = [&](std::size_t x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    for (const auto& [key, n] : together) {
      const std::size_t a = find(static_cast<std::size_t>(key >> 32));
      const std::size_t b = find(ng + static_cast<std::size_t>(key & 0xffffffffULL));
      if (a != b) parent[a] = b;
    }
    std::unordered_map<std::size_t, std::vector<std::pair<std::uint64_t, double>>> components;
    for (const auto& entry : together) components[find(static_cast<std::size_t>(entry.first >> 32))].push_back(entry);
    double idtp = 0.0;
    for (const auto& [root, edges] : components) {
      std::unordered_map<std::size_t, std::size_t> rows, cols;
      for (const auto& [key, n] : edges) {
        rows.emplace(static_cast<std::size_t>(key >> 32), rows.size());
        cols.emplace(static_cast<std::size_t>(key & 0xffffffffULL), cols.size());
      }
      std::vector<double> cost(rows.size() * cols.size(), kAssignmentForbidden);
      for (const auto& [key, n] : edges) {
        cost[rows.at(static_cast<std::size_t>(key >> 32)) * cols.size() +
             cols.at(static_cast<std::size_t>(key & 0xffffffffULL))] = -n;
      }
      const std::vector<int> a = min_cost_assignment(cost, rows.size(), cols.size());
      for (std::size_t g = 0; g < rows.size(); ++g) {
        if (a[g] >= 0) idtp -= cost[g * cols.size() + static_cast<std::size_t>(a[g])];
      }
    }
    r.idtp = static_cast<std::int64_t>(std::llround(idtp));
    r.idfn = r.gt_objects - r.idtp;
    r.idfp = r.tracker_objects - r.idtp;
    r.idf1 = (r.gt_objects + r.tracker_objects) > 0 ? 2.0 * d(r.idtp) / d(r.gt_objects + r.tracker_objects) : 0.0;
    r.idp = r.tracker_objects > 0 ? d(r.idtp) / d(r.tracker_objects) : 0.0;
    r.idr = r.gt_objects > 0 ? d(r.idtp) / d(r.gt_objects) : 0.0;
  }

  HotaMetrics& h = r.hota;
  for (int k = 0; k < kAlphas; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    double ass_sum = 0.0;
    for (const auto& [key, m] : matches[ku]) {
      const std::size_t g = static_cast<std::size_t>(key >> 32);
      const std::size_t t = static_cast<std::size_t>(key & 0xffffffffULL);
      ass_sum += m * (m / (gt_count[g] + tr_count[t] - m));
    }
    const double assa = ass_sum / std::max(1.0, tp[ku]);
    const double deta = tp[ku] / std::max(1.0, tp[ku] + fn[ku] + fp[ku]);
    const double loca = std::max(1e-10, loc[ku]) / std::max(1e-10, tp[ku]);
    h.alphas.push_back(0.05 * (k + 1));
    h.assa_per_alpha.push_back(assa);
    h.deta_per_alpha.push_back(deta);
    h.hota_per_alpha.push_back(std::sqrt(deta * assa));
    h.hota += std::sqrt(deta * assa) / kAlphas;
    h.deta += deta / kAlphas;
    h.assa += assa / kAlphas;
    h.loca += loca / kAlphas;
  }
  return r;
}

const char* class_group_name(ClassGroup group) noexcept {
  switch (group) {
    case ClassGroup::kVehicles: return "vehicles";
    case ClassGroup::kPersons: return "persons";
    case ClassGroup::kAll: break;
  }
  return "all";
}

bool parse_class_group(std::string_view name, ClassGroup& group) noexcept {
  for (const ClassGroup g : {ClassGroup::kAll, ClassGroup::kVehicles, ClassGroup::kPersons}) {
    if (name == class_group_name(g)) {
      group = g;
      return true;
    }
  }
  return false;
}

bool in_group(ClassGroup group, ObjectClass c) noexcept {
  const bool person = c == ObjectClass::kPedestrian || c == ObjectClass::kCyclist;
  return group == ClassGroup::kAll || (group == ClassGroup::kPersons) == person;
}

bool matches_in_group(ClassGroup group, ObjectClass c) noexcept {
  return c == ObjectClass::kUnknown || in_group(group, c);
}

TrackEvalResult evaluate_tracks(std::span<const GroundTruthRow> truth, std::span<const output::OutputRow> tracks,
                                const TrackEvalConfig& config, std::vector<TrackMatch>* matches) {
  // Truth frames by time stamp.
  std::vector<std::size_t> order(truth.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return truth[a].time_ns < truth[b].time_ns; });
  std::vector<TimestampNs> times;
  std::vector<std::vector<const GroundTruthRow*>> gt_frames;
  for (const std::size_t k : order) {
    if (times.empty() || times.back() != truth[k].time_ns) {
      times.push_back(truth[k].time_ns);
      gt_frames.emplace_back();
    }
    gt_frames.back().push_back(&truth[k]);
  }
  std::vector<std::vector<const output::OutputRow*>> hyp_frames(times.size());
  std::int64_t outside = 0, duplicates = 0;
  for (const output::OutputRow& row : tracks) {
    if (config.skip_tentative && row.status == TrackStatus::kTentative) continue;
    const auto it = std::lower_bound(times.begin(), times.end(), row.time_ns);
    std::size_t best = times.size();
    DurationNs best_dt = std::numeric_limits<DurationNs>::max();
    if (it != times.end()) {
      best = static_cast<std::size_t>(it - times.begin());
      best_dt = *it - row.time_ns;
    }
    if (it != times.begin() && row.time_ns - *(it - 1) < best_dt) {
      best = static_cast<std::size_t>(it - times.begin()) - 1;
      best_dt = row.time_ns - *(it - 1);
    }
    if (best == times.size() || best_dt > config.time_tolerance_ns) {
      ++outside;
      continue;
    }
    hyp_frames[best].push_back(&row);
  }
  MotAccumulator acc(config);
  std::vector<FrameObject> g, hy;
  std::vector<double> gr, hr;
  std::vector<std::size_t> hyp_rows;  // per hypothesis of the frame: its row in `tracks`
  std::vector<std::pair<std::size_t, std::size_t>> matched;
  for (std::size_t f = 0; f < times.size(); ++f) {
    if (config.frames == FrameSelection::kTrackTicks && hyp_frames[f].empty()) continue;
    double ref_x = 0.0, ref_y = 0.0;
    for (const GroundTruthRow* row : gt_frames[f]) {
      if (row->ref_x_m && row->ref_y_m) {
        ref_x = *row->ref_x_m;
        ref_y = *row->ref_y_m;
        break;
      }
    }
    g.clear();
    hy.clear();
    gr.clear();
    hr.clear();
    hyp_rows.clear();
    for (const GroundTruthRow* row : gt_frames[f]) {
      if (std::any_of(g.begin(), g.end(), [&](const FrameObject& o) { return o.id == row->id; })) {
        ++duplicates;
        continue;
      }
      g.push_back(FrameObject{row->id, row->x_m, row->y_m, row->length_m, row->width_m, row->heading_deg,
                              row->speed_mps, !row->visible || !in_group(config.classes, row->object_class)});
      gr.push_back(std::hypot(row->x_m - ref_x, row->y_m - ref_y));
    }
    for (const output::OutputRow* row : hyp_frames[f]) {
      if (!matches_in_group(config.classes, row->object_class)) continue;
      if (std::any_of(hy.begin(), hy.end(), [&](const FrameObject& o) { return o.id == row->id; })) {
        ++duplicates;
        continue;
      }
      hy.push_back(FrameObject{row->id, row->pos_x_sv_m, row->pos_y_sv_m, row->dim_x_sv, row->dim_y_sv,
                               row->heading_sv_m_deg, row->speed_sv,
                               !in_group(config.classes, row->object_class)});
      hyp_rows.push_back(static_cast<std::size_t>(row - tracks.data()));
      hr.push_back(std::hypot(row->pos_x_sv_m - ref_x, row->pos_y_sv_m - ref_y));
    }
    acc.add_frame(g, hy, gr, hr, matches != nullptr ? &matched : nullptr);
    if (matches != nullptr) {
      for (const auto& [i, j] : matched) {
        matches->push_back(TrackMatch{.time_ns = times[f],
                                      .truth_id = g[i].id,
                                      .track_id = hy[j].id,
                                      .track_row = hyp_rows[j],
                                      .distance_m = std::hypot(g[i].x_m - hy[j].x_m, g[i].y_m - hy[j].y_m),
                                      .counted = !g[i].dont_care});
      }
    }
  }
  TrackEvalResult r = acc.result();
  r.track_rows_outside_frames = outside;
  r.duplicate_rows = duplicates;
  return r;
}

std::vector<IdSwitchEvent> id_switch_events(std::span<const TrackMatch> matches) {
  std::vector<IdSwitchEvent> out;
  std::unordered_map<std::uint64_t, std::uint64_t> last;
  for (const TrackMatch& m : matches) {
    const auto it = last.find(m.truth_id);
    if (m.counted && it != last.end() && it->second != m.track_id) {
      out.push_back({m.time_ns, m.truth_id, it->second, m.track_id});
    }
    last[m.truth_id] = m.track_id;
  }
  return out;
}

}  // namespace cooptraj::metrics
