// The post-processing pipeline: group -> de-noise (map + Frenet) -> link -> fill -> merge -> bound the kinematics ->
// resolve overlaps -> flag.

#include "cooptraj/postprocess/postprocess.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <string>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/common/oriented_box.hpp"
#include "cooptraj/postprocess/kalman.hpp"
#include "cooptraj/postprocess/kinematics.hpp"
#include "cooptraj/postprocess/linking.hpp"
#include "cooptraj/postprocess/reconstruction.hpp"

namespace cooptraj::postprocess {

namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kRadPerDeg = std::numbers::pi / 180.0;
/// A piece end's speed comes from its displacement over at least this [s].
constexpr double kMinSpeedSpanS = 0.3;

bool finite(double v) { return std::isfinite(v); }

/// Whether a flag column of the row reads "1".
bool flag_set(const output::OutputRow& r, const char* column) {
  const auto it = r.extra.find(column);
  return it != r.extra.end() && it->second == "1";
}

/// Clears a non-finite optional cell; returns whether it did.
bool clear_nonfinite(std::optional<double>& v) {
  if (v && !std::isfinite(*v)) {
    v.reset();
    return true;
  }
  return false;
}

struct NisAccumulator {
  double map_sum = 0;
  std::size_t map_n = 0;
  double fre_sum = 0;
  std::size_t fre_n = 0;
};

struct Track {
  std::uint64_t id = 0;
  std::vector<output::OutputRow> rows;
  std::vector<bool> outlier;
  bool filtered = false;
};

/// Central difference of `values` over +-h samples (one-sided at the ends) [unit/s].
std::vector<double> derivative(const std::vector<TimestampNs>& t, const std::vector<double>& values, std::size_t h) {
  const std::size_t n = values.size();
  std::vector<double> out(n, 0.0);
  if (n < 2) return out;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t lo = k >= h ? k - h : 0;
    const std::size_t hi = std::min(n - 1, k + h);
    const double dt = to_seconds(t[hi] - t[lo]);
    out[k] = dt > 0 ? (values[hi] - values[lo]) / dt : 0.0;
  }
  return out;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

bool has_all_frenet(const std::vector<output::OutputRow>& rows) {
  return std::all_of(rows.begin(), rows.end(), [](const auto& r) { return r.pos_x_sv_f.has_value(); });
}

// Consistency part of the noise estimate: speed and heading columns against
// the positions' displacement over +-5 samples (a second at 10 Hz), spans of
// at least 0.6 s, headings only over chords of at least 5 m (moving).
constexpr std::size_t kConsistencyHalfWindow = 5;
constexpr double kConsistencyMinSpanS = 0.6;
constexpr double kConsistencyMinChordM = 5.0;

/// Estimated (or fixed) noise of every channel.

void choose_noise(const std::vector<Track>& tracks, const PostprocessConfig& config, const RoadFrame* road,
                  PostprocessReport& report) {
  const FilterConfig& f = config.filter;
  MapNoise map{f.position_sigma_m, f.heading_sigma_deg * kRadPerDeg, f.speed_sigma_mps};
  FrenetNoise fre{f.position_sigma_m, f.position_sigma_m, f.speed_sigma_mps};
  if (f.noise_source == NoiseSource::kEstimate) {
    std::vector<double> pos, head, speed, s, d;
    MotionResiduals motion;
    for (const Track& tr : tracks) {
      if (tr.rows.size() < f.min_track_samples) continue;
      std::vector<TimestampNs> t;
      std::vector<double> x, y, h, v, sv, dv;
      for (const auto& r : tr.rows) {
        t.push_back(r.time_ns);
        x.push_back(r.pos_x_sv_m);
        y.push_back(r.pos_y_sv_m);
        h.push_back(r.heading_sv_m_deg * kRadPerDeg);
        v.push_back(r.speed_sv);
      }
      append_second_differences(t, x, pos);
      append_second_differences(t, y, pos);
      append_second_differences(t, unwrap_angles(h), head);
      append_second_differences(t, v, speed);
      append_motion_residuals(t, x, y, h, v, kConsistencyHalfWindow, kConsistencyMinSpanS, kConsistencyMinChordM,
                              motion);
      if (road == nullptr && has_all_frenet(tr.rows)) {
        for (const auto& r : tr.rows) sv.push_back(*r.pos_x_sv_f);
        append_second_differences(t, sv, s);
        if (std::all_of(tr.rows.begin(), tr.rows.end(), [](const auto& r) { return r.pos_y_sv_f.has_value(); })) {
          for (const auto& r : tr.rows) dv.push_back(*r.pos_y_sv_f);
          append_second_differences(t, dv, d);
        }
      }
    }
    auto pick = [](std::vector<double>& diffs, double floor) {
      const auto est = robust_sigma_from_second_differences(std::move(diffs));
      return est ? std::max(*est, floor) : floor;
    };
    const bool any = pos.size() >= 8;
    const std::optional<double> position_est = robust_sigma_from_second_differences(pos);
    map.position_sigma_m = position_est ? std::max(*position_est, f.position_sigma_m) : f.position_sigma_m;
    map.heading_sigma_rad = pick(head, f.heading_sigma_deg * kRadPerDeg);
    map.speed_sigma_mps = pick(speed, f.speed_sigma_mps);
    // The speed and heading columns against the motion the positions show
    // over a second: less the positions' share (two positions over the
    // span), what remains is their own error. It is correlated over seconds
    // and heavy-tailed (a tracker's speed lags a manoeuvre, its box heading
    // swings with the view): a robust scale would cut the tail off and the
    // filter would reject good positions for disagreeing with them.
    const double position_noise = position_est.value_or(0.0);  // unfloored: the positions' real share
    if (const auto resid = sigma_from_95th_percentile(motion.speed_mps)) {
      const double from_positions = std::sqrt(2.0) * position_noise / median_of(motion.span_s);
      map.speed_sigma_mps =
          std::max(map.speed_sigma_mps, std::sqrt(std::max(0.0, *resid * *resid - from_positions * from_positions)));
    }
    if (const auto resid = sigma_from_95th_percentile(motion.heading_rad)) {
      const double from_positions = std::sqrt(2.0) * position_noise / median_of(motion.chord_m);
      map.heading_sigma_rad = std::max(map.heading_sigma_rad,
                                       std::sqrt(std::max(0.0, *resid * *resid - from_positions * from_positions)));
    }
    if (road != nullptr) {
      // The world model maps positions: Frenet noise is the map noise.
      fre = {map.position_sigma_m, map.position_sigma_m, map.speed_sigma_mps};
    } else {
      fre.s_sigma_m = s.size() >= 8 ? pick(s, f.position_sigma_m) : map.position_sigma_m;
      fre.d_sigma_m = d.size() >= 8 ? pick(d, f.position_sigma_m) : map.position_sigma_m;
      fre.speed_sigma_mps = map.speed_sigma_mps;
    }
    report.noise_estimated = any;
  }
  report.map_noise = map;
  report.frenet_noise = fre;
}

/// The Frenet and lane columns of a row from the road frame (cleared where it cannot place the row).
void place_on_road(output::OutputRow& r, const std::optional<FrenetSample>& fs) {
  if (fs) {
    r.pos_x_sv_f = fs->s_m;
    r.pos_y_sv_f = fs->d_m;
    r.lanelet_id_sv = fs->lanelet_id;
    r.lane_id_sv = fs->lane_id;
    r.total_lanes = fs->total_lanes;
  } else {
    r.pos_x_sv_f.reset();
    r.pos_y_sv_f.reset();
    r.lanelet_id_sv.reset();
    r.lane_id_sv.reset();
    r.total_lanes.reset();
  }
}

/// De-noises one track in place (map frame, then Frenet), sets its outlier flags.
void refine_track(Track& tr, const PostprocessConfig& config, const RoadFrame* road, PostprocessReport& report,
                  std::size_t& frenet_tracks, NisAccumulator& nis) {
  const FilterConfig& f = config.filter;
  const std::size_t n = tr.rows.size();
  std::vector<TimestampNs> t(n);
  std::vector<MapMeasurement> mm(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& r = tr.rows[k];
    t[k] = r.time_ns;
    mm[k] = {r.time_ns, r.pos_x_sv_m, r.pos_y_sv_m, r.heading_sv_m_deg * kRadPerDeg, r.speed_sv};
  }
  // A new track's first velocities are the tracker's prior still converging,
  // not measurements: the speed its first positions show stands in for them.
  const std::size_t birth = std::min(n, f.birth_speed_samples);
  if (birth >= 3) {
    const double span_s = to_seconds(t[birth - 1] - t[0]);
    if (span_s >= kMinSpeedSpanS) {
      const double v0 = std::hypot(mm[birth - 1].x_m - mm[0].x_m, mm[birth - 1].y_m - mm[0].y_m) / span_s;
      for (std::size_t k = 0; k < birth; ++k) mm[k].speed_mps = v0;
      report.birth_speeds_replaced += birth;
    }
  }
  const auto map = smooth_map_track(mm, report.map_noise, f);
  tr.outlier = map.outlier;
  report.filter_restarts += map.restarts;
  nis.map_sum += map.nis_sum;
  nis.map_n += map.nis_count;
  for (bool o : map.outlier) report.outliers_map += o ? 1 : 0;

  // Frenet measurements: from the world model (raw positions) or the input columns.
  std::vector<FrenetMeasurement> fm;
  bool frenet_ok = false;
  if (road != nullptr) {
    frenet_ok = true;
    for (std::size_t k = 0; k < n && frenet_ok; ++k) {
      const auto fs = road->to_frenet(mm[k].x_m, mm[k].y_m, mm[k].heading_rad);
      if (!fs) {
        frenet_ok = false;
        break;
      }
      fm.push_back({t[k], fs->s_m, mm[k].speed_mps * std::cos(mm[k].heading_rad - fs->road_heading_rad), fs->d_m});
    }
  } else if (has_all_frenet(tr.rows)) {
    frenet_ok = true;
    for (std::size_t k = 0; k < n; ++k) {
      fm.push_back({t[k], *tr.rows[k].pos_x_sv_f, mm[k].speed_mps, tr.rows[k].pos_y_sv_f});
    }
  }
  std::optional<TrackFilterResult<FrenetState>> fre;
  if (frenet_ok) {
    fre = smooth_frenet_track(fm, report.frenet_noise, f);
    ++frenet_tracks;
    report.filter_restarts += fre->restarts;
    nis.fre_sum += fre->nis_sum;
    nis.fre_n += fre->nis_count;
    for (std::size_t k = 0; k < n; ++k) {
      report.outliers_frenet += fre->outlier[k] ? 1 : 0;
      tr.outlier[k] = tr.outlier[k] || fre->outlier[k];
    }
  }

  // Speed, velocity, yaw rate and acceleration from the smoothed states by
  // central differences, so that they agree with the smoothed positions.
  std::vector<double> xs(n), ys(n), hs(n);
  for (std::size_t k = 0; k < n; ++k) {
    xs[k] = map.states[k].x_m;
    ys[k] = map.states[k].y_m;
    hs[k] = map.states[k].heading_rad;
  }
  const std::size_t h = f.derivative_half_window;
  const auto vx = derivative(t, xs, h), vy = derivative(t, ys, h), yaw_rate = derivative(t, hs, h);
  std::vector<double> speed(n);
  for (std::size_t k = 0; k < n; ++k) speed[k] = std::hypot(vx[k], vy[k]);
  const auto acc_map = derivative(t, speed, h);

  std::vector<std::optional<FrenetSample>> out_frenet(n);
  std::vector<double> s_out;
  bool s_complete = true;
  for (std::size_t k = 0; k < n; ++k) {
    if (road != nullptr) {
      out_frenet[k] = road->to_frenet(xs[k], ys[k], hs[k]);
      const ObjectClass c = tr.rows[k].object_class;
      const bool person = c == ObjectClass::kPedestrian || c == ObjectClass::kCyclist;
      if (!out_frenet[k] && !person) ++report.road_frame_misses;  // people on a sidewalk have none
    } else if (fre) {
      FrenetSample fs;
      fs.s_m = fre->states[k].s_m;
      fs.d_m = fre->states[k].d_m.value_or(tr.rows[k].pos_y_sv_f.value_or(0.0));
      out_frenet[k] = fs;
    }
    if (out_frenet[k]) {
      s_out.push_back(out_frenet[k]->s_m);
    } else {
      s_complete = false;
    }
  }
  std::vector<double> acc_road;
  if (s_complete && (road != nullptr || fre)) acc_road = derivative(t, derivative(t, s_out, h), h);

  for (std::size_t k = 0; k < n; ++k) {
    auto& r = tr.rows[k];
    const std::optional<double> old_s = r.pos_x_sv_f, old_d = r.pos_y_sv_f;
    r.pos_x_sv_m = xs[k];
    r.pos_y_sv_m = ys[k];
    r.heading_sv_m_deg = wrap_angle(hs[k]) * kDegPerRad;
    if (r.heading_sv_m_deg <= -180.0) r.heading_sv_m_deg = 180.0;
    r.speed_sv = speed[k];
    r.vel_x_sv_m = vx[k];
    r.vel_y_sv_m = vy[k];
    r.yaw_rate_sv_deg = yaw_rate[k] * kDegPerRad;
    r.acc_sv = acc_road.empty() ? acc_map[k] : acc_road[k];
    if (road != nullptr) {
      place_on_road(r, out_frenet[k]);
    } else if (fre) {
      r.pos_x_sv_f = out_frenet[k]->s_m;
      if (fre->states[k].d_m) r.pos_y_sv_f = fre->states[k].d_m;
    }
    if (old_s && r.pos_x_sv_f)
      move_reference_relative(r, *r.pos_x_sv_f - *old_s, (old_d && r.pos_y_sv_f) ? *r.pos_y_sv_f - *old_d : 0.0);
  }
  tr.filtered = true;
}

/// The first and last rows of a piece the filter accepted (not outliers):
/// its ends for linking. Rows beyond them are the filter's predictions in
/// place of rejected ones (a track's last boxes may be another object's).
struct AcceptedSpan {
  std::size_t first = 0, last = 0;
};

AcceptedSpan accepted_span(const Track& tr) {
  AcceptedSpan a{0, tr.rows.size() - 1};
  while (a.first < a.last && a.first < tr.outlier.size() && tr.outlier[a.first]) ++a.first;
  while (a.last > a.first && a.last < tr.outlier.size() && tr.outlier[a.last]) --a.last;
  if (a.first < tr.outlier.size() && tr.outlier[a.first]) a = {0, tr.rows.size() - 1};  // nothing accepted
  return a;
}

PieceEnd piece_end(const Track& tr, const AcceptedSpan& span, bool at_start, const LinkConfig& link) {
  const std::size_t window = link.end_window;
  double speed_span_s = 0;
  const std::size_t lo = span.first, hi = span.last;
  const auto& r = at_start ? tr.rows[lo] : tr.rows[hi];
  PieceEnd e;
  e.id = tr.id;
  e.time_ns = r.time_ns;
  e.x_m = r.pos_x_sv_m;
  e.y_m = r.pos_y_sv_m;
  e.heading_rad = r.heading_sv_m_deg * kRadPerDeg;
  e.speed_mps = r.speed_sv;
  e.s_m = r.pos_x_sv_f;
  e.d_m = r.pos_y_sv_f;
  e.lane_id = r.lane_id_sv;
  std::vector<double> l, w;
  const std::size_t n = hi - lo + 1, m = std::min(window, n);
  for (std::size_t i = 0; i < m; ++i) {
    const auto& ri = at_start ? tr.rows[lo + i] : tr.rows[hi - i];
    l.push_back(ri.dim_x_sv);
    w.push_back(ri.dim_y_sv);
  }
  e.length_m = median_of(l);
  e.width_m = median_of(w);
  std::vector<double> all_l;
  all_l.reserve(tr.rows.size());
  for (const auto& ri : tr.rows) all_l.push_back(ri.dim_x_sv);
  e.piece_length_m = median_of(all_l);
  // Speed from the displacement over the end window: a new track's first
  // velocities are still converging, its positions are not.
  if (m >= 2) {
    const auto& far = at_start ? tr.rows[lo + m - 1] : tr.rows[hi + 1 - m];
    const double span_s = std::abs(to_seconds(far.time_ns - r.time_ns));
    speed_span_s = span_s;
    // In the map frame (over a second the chord is the arc; Frenet s may jump where the reference line does).
    if (span_s >= kMinSpeedSpanS) {
      e.speed_mps = std::hypot(r.pos_x_sv_m - far.pos_x_sv_m, r.pos_y_sv_m - far.pos_y_sv_m) / span_s;
    }
  }
  // The displacement of two positions, each with end_position_sigma_m, over
  // the window; a row's own speed (shorter pieces) is as poor as the shortest window's.
  e.speed_sigma_mps = std::sqrt(2.0) * link.end_position_sigma_m / std::max(speed_span_s, kMinSpeedSpanS);
  return e;
}

GapEnd gap_end(const output::OutputRow& r, double speed_mps) {
  return {r.time_ns, r.pos_x_sv_m, r.pos_y_sv_m, r.heading_sv_m_deg * kRadPerDeg, speed_mps, r.pos_x_sv_f,
          r.pos_y_sv_f};
}

std::optional<double> lerp(const std::optional<double>& a, const std::optional<double>& b, double w) {
  if (!a || !b) return std::nullopt;
  return (1 - w) * *a + w * *b;
}

/// Rows filling the gap between `a` (old) and `b` (new), flagged reconstructed;
/// the predictions use the pieces' end speeds (see piece_end), not the rows'.
/// `samples` receives the gap samples the rows were made from.
std::vector<output::OutputRow> fill_gap(const output::OutputRow& a, double a_speed_mps, const output::OutputRow& b,
                                        double b_speed_mps, std::uint64_t id, const PostprocessConfig& config,
                                        const RoadFrame* road, std::vector<GapSample>& samples) {
  std::vector<output::OutputRow> out;
  const double T = to_seconds(b.time_ns - a.time_ns);
  GapEnd from = gap_end(a, a_speed_mps), to = gap_end(b, b_speed_mps);
  if (config.reconstruction.speed == GapSpeed::kGapMean) from.speed_mps = to.speed_mps = gap_mean_speed(from, to);
  samples = reconstruct_gap(from, to, config.reconstruction.sample_period_ns);
  for (const GapSample& g : samples) {
    output::OutputRow r = a;
    const double wb = 1.0 - g.weight_forward;
    r.id = id;
    r.time_ns = g.time_ns;
    r.pos_x_sv_m = g.x_m;
    r.pos_y_sv_m = g.y_m;
    r.pos_z_sv_m = (1 - wb) * a.pos_z_sv_m + wb * b.pos_z_sv_m;
    r.heading_sv_m_deg = g.heading_rad * kDegPerRad;
    r.speed_sv = g.speed_mps;
    r.vel_x_sv_m = g.speed_mps * std::cos(g.heading_rad);
    r.vel_y_sv_m = g.speed_mps * std::sin(g.heading_rad);
    r.yaw_rate_sv_deg = wrap_angle((b.heading_sv_m_deg - a.heading_sv_m_deg) * kRadPerDeg) * kDegPerRad / T;
    r.acc_sv = (b_speed_mps - a_speed_mps) / T;
    r.dim_x_sv = (1 - wb) * a.dim_x_sv + wb * b.dim_x_sv;
    r.dim_y_sv = (1 - wb) * a.dim_y_sv + wb * b.dim_y_sv;
    r.dim_z_sv = (1 - wb) * a.dim_z_sv + wb * b.dim_z_sv;
    r.score = std::min(a.score, b.score);
    r.status = TrackStatus::kCoasting;  // predicted, not observed
    r.observed_by.clear();
    r.extra.clear();
    const auto& nearer = wb < 0.5 ? a : b;
    if (road != nullptr) {
      const auto fs = road->to_frenet(g.x_m, g.y_m, g.heading_rad);
      r.pos_x_sv_f = fs ? std::optional<double>(fs->s_m) : std::nullopt;
      r.pos_y_sv_f = fs ? std::optional<double>(fs->d_m) : std::nullopt;
      r.lanelet_id_sv = fs ? std::optional<std::int64_t>(fs->lanelet_id) : std::nullopt;
      r.lane_id_sv = fs ? std::optional<std::int32_t>(fs->lane_id) : std::nullopt;
      r.total_lanes = fs ? std::optional<std::int32_t>(fs->total_lanes) : std::nullopt;
    } else {
      r.pos_x_sv_f = g.s_m;
      r.pos_y_sv_f = g.d_m;
      r.lanelet_id_sv = nearer.lanelet_id_sv;
      r.lane_id_sv = nearer.lane_id_sv;
      r.total_lanes = nearer.total_lanes;
    }
    r.distance_sv = lerp(a.distance_sv, b.distance_sv, wb);
    r.closest_distance_longitudinal = lerp(a.closest_distance_longitudinal, b.closest_distance_longitudinal, wb);
    r.closest_distance_lateral = lerp(a.closest_distance_lateral, b.closest_distance_lateral, wb);
    r.extra[kOutlierReplacedColumn] = "0";
    r.extra[kReconstructedColumn] = "1";
    r.extra[kMergedFromColumn] = "";
    out.push_back(std::move(r));
  }
  return out;
}

/// Step 1: the rows grouped into tracks, each sorted by time; rows with a
/// non-finite required value and repeated times of a track are skipped.
std::vector<Track> group_tracks(std::span<const output::OutputRow> rows, PostprocessReport& report) {
  std::map<std::uint64_t, Track> by_id;
  for (const auto& in : rows) {
    output::OutputRow r = in;
    const bool ok = finite(r.pos_x_sv_m) && finite(r.pos_y_sv_m) && finite(r.heading_sv_m_deg) &&
                    finite(r.speed_sv) && finite(r.dim_x_sv) && finite(r.dim_y_sv) && finite(r.dim_z_sv) &&
                    finite(r.pos_z_sv_m) && finite(r.vel_x_sv_m) && finite(r.vel_y_sv_m) && finite(r.yaw_rate_sv_deg);
    if (!ok) {
      ++report.skipped_nonfinite_rows;
      continue;
    }
    for (auto* v : {&r.distance_sv, &r.pos_x_sv_f, &r.pos_y_sv_f, &r.acc_sv, &r.closest_distance_longitudinal,
                    &r.closest_distance_lateral}) {
      (void)clear_nonfinite(*v);
    }
    Track& tr = by_id[r.id];
    tr.id = r.id;
    if (!tr.rows.empty() && r.time_ns < tr.rows.back().time_ns) ++report.reordered_rows;
    tr.rows.push_back(std::move(r));
  }
  std::vector<Track> tracks;
  for (auto& [id, tr] : by_id) {
    std::stable_sort(tr.rows.begin(), tr.rows.end(),
                     [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
    std::vector<output::OutputRow> unique;
    for (auto& r : tr.rows) {
      if (!unique.empty() && unique.back().time_ns == r.time_ns) {
        ++report.skipped_duplicate_rows;
        continue;
      }
      unique.push_back(std::move(r));
    }
    tr.rows = std::move(unique);
    tr.outlier.assign(tr.rows.size(), false);
    tracks.push_back(std::move(tr));
  }
  return tracks;
}

/// Step 2: the measurement noise, then de-noising and outlier rejection of
/// every track with enough samples.
void refine_tracks(std::vector<Track>& tracks, const PostprocessConfig& config, const RoadFrame* road_frame,
                   PostprocessReport& report) {
  choose_noise(tracks, config, road_frame, report);
  std::size_t frenet_tracks = 0;
  NisAccumulator nis;
  for (Track& tr : tracks) {
    if (tr.rows.size() < config.filter.min_track_samples) {
      ++report.short_tracks;
      report.short_track_rows += tr.rows.size();
      continue;
    }
    refine_track(tr, config, road_frame, report, frenet_tracks, nis);
  }
  report.frenet_source = road_frame != nullptr ? "map" : (frenet_tracks > 0 ? "input" : "none");
  report.nis_mean_map = nis.map_n > 0 ? nis.map_sum / static_cast<double>(nis.map_n) : 0.0;
  report.nis_mean_frenet = nis.fre_n > 0 ? nis.fre_sum / static_cast<double>(nis.fre_n) : 0.0;
}

/// The pieces (the filtered tracks) and the links that chain them.
struct Chains {
  std::vector<std::size_t> piece_track;  ///< piece -> index into the tracks
  std::vector<PieceEnd> ends, starts;
  std::vector<AcceptedSpan> spans;       ///< per piece: its first and last accepted rows
  std::vector<std::ptrdiff_t> next, prev;  ///< the linked piece after / before, -1 = none
  std::vector<LinkScore> next_score;     ///< the fuzzy link to the next piece
  std::vector<std::optional<ReentryLink>> next_reentry;  ///< or the re-entry link
};

/// Step 3: discontinuity detection over all filtered pieces at once, fuzzy
/// links first, then re-entries after longer gaps.
Chains link_pieces(const std::vector<Track>& tracks, const PostprocessConfig& config, PostprocessReport& report) {
  std::vector<std::size_t> piece_track;
  std::vector<PieceEnd> ends, starts;
  std::vector<AcceptedSpan> spans;  ///< per piece: its first and last accepted rows
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    if (!tracks[i].filtered) continue;
    piece_track.push_back(i);
    spans.push_back(accepted_span(tracks[i]));
    ends.push_back(piece_end(tracks[i], spans.back(), false, config.link));
    starts.push_back(piece_end(tracks[i], spans.back(), true, config.link));
  }
  std::vector<Link> links;
  if (config.link.enabled) {
    for (const auto& e : ends) {
      for (const auto& s : starts) {
        if (e.id == s.id) continue;
        const LinkScore sc = score_link(e, s, config.link);
        if (sc.gate == LinkGate::kNotAfter || sc.gate == LinkGate::kBeyondHorizon) continue;
        ++report.link_candidates;
        report.rejected_lane += sc.gate == LinkGate::kLane ? 1 : 0;
        report.rejected_implied_speed += sc.gate == LinkGate::kImpliedSpeed ? 1 : 0;
        report.rejected_score += sc.gate == LinkGate::kBelowThreshold ? 1 : 0;
      }
    }
    links = decide_links(ends, starts, config.link);
    // An overlapping pair must still run forward: the new piece starts and
    // ends after the old one does (no cycles).
    std::erase_if(links, [&](const Link& l) {
      return starts[l.new_index].time_ns <= starts[l.old_index].time_ns ||
             ends[l.new_index].time_ns <= ends[l.old_index].time_ns;
    });
  }
  const std::size_t np = piece_track.size();
  std::vector<std::ptrdiff_t> next(np, -1), prev(np, -1);
  std::vector<LinkScore> next_score(np);
  for (const Link& l : links) {
    next[l.old_index] = static_cast<std::ptrdiff_t>(l.new_index);
    prev[l.new_index] = static_cast<std::ptrdiff_t>(l.old_index);
    next_score[l.old_index] = l.score;
  }
  // Second stage: re-entries after longer gaps, among the chain ends left
  // (a start after an end: no cycle).
  std::vector<std::optional<ReentryLink>> next_reentry(np);
  if (config.link.enabled) {
    std::vector<bool> end_free(np), start_free(np);
    for (std::size_t p = 0; p < np; ++p) {
      end_free[p] = next[p] < 0;
      start_free[p] = prev[p] < 0;
    }
    for (const ReentryLink& l : decide_reentry_links(ends, starts, end_free, start_free, config.link.reentry)) {
      next[l.old_index] = static_cast<std::ptrdiff_t>(l.new_index);
      prev[l.new_index] = static_cast<std::ptrdiff_t>(l.old_index);
      next_reentry[l.old_index] = l;
      ++report.reentry_links;
    }
  }
  return Chains{std::move(piece_track), std::move(ends),      std::move(starts),     std::move(spans),
                std::move(next),        std::move(prev),      std::move(next_score), std::move(next_reentry)};
}

/// Step 4: the output rows: flags, merging (a chain keeps its oldest id) and
/// reconstruction of the gaps; unfiltered tracks pass through.
std::vector<output::OutputRow> merge_chains(std::vector<Track>& tracks, const Chains& chains,
                                            const PostprocessConfig& config, const RoadFrame* road_frame,
                                            PostprocessReport& report) {
  const auto& [piece_track, ends, starts, spans, next, prev, next_score, next_reentry] = chains;
  const std::size_t np = piece_track.size();
  for (Track& tr : tracks) {
    for (std::size_t k = 0; k < tr.rows.size(); ++k) {
      auto& r = tr.rows[k];
      r.extra[kOutlierReplacedColumn] = tr.outlier[k] ? "1" : "0";
      r.extra[kReconstructedColumn] = "0";
      r.extra[kMergedFromColumn] = "";
      report.outlier_rows += tr.outlier[k] ? 1 : 0;
    }
  }
  std::vector<output::OutputRow> out;
  std::vector<bool> emitted(tracks.size(), false);
  for (std::size_t p = 0; p < np; ++p) {
    if (prev[p] >= 0) continue;  // not a chain head
    const std::uint64_t chain_id = tracks[piece_track[p]].id;
    const bool merged = next[p] >= 0;
    for (std::ptrdiff_t q = static_cast<std::ptrdiff_t>(p); q >= 0; q = next[static_cast<std::size_t>(q)]) {
      Track& tr = tracks[piece_track[static_cast<std::size_t>(q)]];
      emitted[piece_track[static_cast<std::size_t>(q)]] = true;
      const std::ptrdiff_t nq = next[static_cast<std::size_t>(q)];
      // A linked end is the last (first) accepted row: the predictions past it go.
      const AcceptedSpan& span = spans[static_cast<std::size_t>(q)];
      const std::size_t first = prev[static_cast<std::size_t>(q)] >= 0 ? span.first : 0;
      const std::size_t last = nq >= 0 ? span.last : tr.rows.size() - 1;
      report.linked_end_outliers_dropped += first + (tr.rows.size() - 1 - last);
      // Where the pieces overlap, the new one's rows stand (the old one was coasting).
      const Track* nt = nq < 0 ? nullptr : &tracks[piece_track[static_cast<std::size_t>(nq)]];
      const output::OutputRow* next_first = nt == nullptr ? nullptr : &nt->rows[spans[static_cast<std::size_t>(nq)].first];
      const TimestampNs until = nt == nullptr ? std::numeric_limits<TimestampNs>::max() : next_first->time_ns;
      std::size_t overlapped = 0;
      for (std::size_t k = first; k <= last; ++k) {
        auto& r = tr.rows[k];
        if (r.time_ns >= until) {
          ++overlapped;
          continue;
        }
        if (merged) r.extra[kMergedFromColumn] = std::to_string(r.id);
        r.id = chain_id;
        out.push_back(r);
      }
      report.overlap_rows_dropped += overlapped;
      if (nt == nullptr) break;
      std::vector<output::OutputRow> filled;
      std::vector<GapSample> predictions;
      const output::OutputRow& end_row = tr.rows[last];
      const bool long_gap = to_seconds(next_first->time_ns - end_row.time_ns) > config.reconstruction.max_gap_s;
      report.unfilled_gaps += long_gap ? 1 : 0;
      if (config.reconstruction.enabled && overlapped == 0 && !long_gap) {
        filled = fill_gap(end_row, ends[static_cast<std::size_t>(q)].speed_mps, *next_first,
                          starts[static_cast<std::size_t>(nq)].speed_mps, chain_id, config, road_frame, predictions);
      }
      LinkRecord record{.old_id = tr.id,
                        .new_id = nt->id,
                        .filled_rows = filled.size(),
                        .id_after = chain_id,
                        .predictions = std::move(predictions)};
      if (const auto& re = next_reentry[static_cast<std::size_t>(q)]) {
        record.reentry = true;
        record.gap_s = re->score.gap_s;
        record.reentry_cost = re->score.cost;
        record.reentry_margin = re->margin;
      } else {
        const LinkScore& sc = next_score[static_cast<std::size_t>(q)];
        record.gap_s = sc.gap_s;
        record.theta = sc.theta;
        record.theta_downtrack = sc.theta_downtrack;
        record.theta_speed = sc.theta_speed;
        record.theta_box = sc.theta_box;
        record.implied_speed_mps = sc.implied_speed_mps;
      }
      report.links.push_back(record);
      report.reconstructed_rows += filled.size();
      for (auto& r : filled) out.push_back(std::move(r));
    }
  }
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    if (emitted[i]) continue;
    for (auto& r : tracks[i].rows) out.push_back(std::move(r));
  }
  return out;
}

/// Step 6: rows of two trajectories whose boxes overlap at one instant
/// (BEV IoU > overlap.max_iou): two vehicles cannot, so one row is wrong. A
/// reconstructed row (a prediction across a gap) gives way to a measured one;
/// of two measured rows, the one of the shorter trajectory gives way (a
/// duplicate track of a vehicle, or one that strayed onto a neighbour).
void resolve_overlaps(std::vector<output::OutputRow>& rows, const OverlapConfig& config, PostprocessReport& report) {
  if (!config.enabled) return;
  std::map<std::uint64_t, std::size_t> rows_of_id;
  std::map<TimestampNs, std::vector<std::size_t>> at;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ++rows_of_id[rows[i].id];
    at[rows[i].time_ns].push_back(i);
  }
  const auto reconstructed = [&](std::size_t i) { return flag_set(rows[i], kReconstructedColumn); };
  const auto box = [&](std::size_t i) {
    const auto& r = rows[i];
    return OrientedBox2D{r.pos_x_sv_m, r.pos_y_sv_m, r.dim_x_sv, r.dim_y_sv, r.heading_sv_m_deg * kRadPerDeg};
  };
  std::vector<char> drop(rows.size(), 0);
  for (const auto& [t, index] : at) {
    for (std::size_t a = 0; a < index.size(); ++a) {
      for (std::size_t b = a + 1; b < index.size(); ++b) {
        const std::size_t i = index[a], j = index[b];
        if (drop[i] != 0 || drop[j] != 0 || rows[i].id == rows[j].id) continue;
        const auto& ri = rows[i];
        const auto& rj = rows[j];
        const double reach = 0.5 * (std::hypot(ri.dim_x_sv, ri.dim_y_sv) + std::hypot(rj.dim_x_sv, rj.dim_y_sv));
        if (std::hypot(ri.pos_x_sv_m - rj.pos_x_sv_m, ri.pos_y_sv_m - rj.pos_y_sv_m) > reach) continue;
        if (iou_bev(box(i), box(j)) <= config.max_iou) continue;
        std::size_t loser = 0;
        if (reconstructed(i) != reconstructed(j)) {
          loser = reconstructed(i) ? i : j;
          ++report.overlap_reconstructed_rows_removed;
        } else {
          const std::size_t ni = rows_of_id[ri.id], nj = rows_of_id[rj.id];
          loser = ni != nj ? (ni < nj ? i : j) : (ri.id > rj.id ? i : j);
          ++(reconstructed(i) ? report.overlap_reconstructed_rows_removed : report.overlap_measured_rows_removed);
        }
        drop[loser] = 1;
      }
    }
  }
  std::size_t keep = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (drop[i] != 0) continue;
    if (keep != i) rows[keep] = std::move(rows[i]);
    ++keep;
  }
  rows.resize(keep);
}

/// Step 5: the motion along every trajectory within the plausibility bounds
/// (kinematics.hpp): per span of one ID without a step longer than
/// kinematics.max_step_s, the distance travelled along its path is re-solved,
/// the rows are moved along the path to it, and speed and acceleration become
/// its derivatives.
void bound_kinematics(std::vector<output::OutputRow>& rows, const KinematicsConfig& config, const RoadFrame* road,
                      PostprocessReport& report) {
  for (auto& r : rows) r.extra[kHardManoeuvreColumn] = "0";
  if (!config.enabled) return;
  std::map<std::uint64_t, std::vector<std::size_t>> by_id;
  for (std::size_t i = 0; i < rows.size(); ++i) by_id[rows[i].id].push_back(i);
  const auto max_step = static_cast<DurationNs>(config.max_step_s * 1e9);
  for (auto& [id, index] : by_id) {
    std::sort(index.begin(), index.end(),
              [&](std::size_t a, std::size_t b) { return rows[a].time_ns < rows[b].time_ns; });
    std::size_t begin = 0;
    for (std::size_t e = 1; e <= index.size(); ++e) {
      if (e < index.size() && rows[index[e]].time_ns - rows[index[e - 1]].time_ns <= max_step) continue;
      const std::span<const std::size_t> span(index.data() + begin, e - begin);
      begin = e;
      if (span.size() < 4) continue;
      const std::size_t n = span.size();
      // The path: the rows' positions; s = distance along it.
      std::vector<TimestampNs> t(n);
      std::vector<double> px(n), py(n), path_s(n, 0.0), w(n, 1.0);
      for (std::size_t k = 0; k < n; ++k) {
        const auto& r = rows[span[k]];
        t[k] = r.time_ns;
        px[k] = r.pos_x_sv_m;
        py[k] = r.pos_y_sv_m;
        if (k > 0) path_s[k] = path_s[k - 1] + std::hypot(px[k] - px[k - 1], py[k] - py[k - 1]);
        if (flag_set(r, kReconstructedColumn)) {
          w[k] = config.reconstructed_weight;
        } else if (flag_set(r, kOutlierReplacedColumn)) {
          w[k] = config.outlier_weight;
        }
      }
      const KinematicsResult kin = smooth_kinematics(t, path_s, w, config);
      report.kinematics_unconverged_spans += kin.converged ? 0 : 1;
      ++report.kinematics_spans;
      report.kinematics_bounded_rows += kin.bounded_samples;
      std::size_t seg = 0;
      for (std::size_t k = 0; k < n; ++k) {
        auto& r = rows[span[k]];
        const double target = std::clamp(kin.s_m[k], path_s.front(), path_s.back());
        while (seg + 2 < n && path_s[seg + 1] < target) ++seg;
        while (seg > 0 && path_s[seg] > target) --seg;
        const double len = path_s[seg + 1] - path_s[seg];
        const double f = len > 1e-9 ? std::clamp((target - path_s[seg]) / len, 0.0, 1.0) : 0.0;
        const double x = px[seg] + f * (px[seg + 1] - px[seg]);
        const double y = py[seg] + f * (py[seg + 1] - py[seg]);
        const double ds = target - path_s[k];
        report.kinematics_max_shift_m = std::max(report.kinematics_max_shift_m, std::abs(ds));
        // The direction of travel: the path's segment here, else the row's heading.
        double ux = std::cos(r.heading_sv_m_deg * kRadPerDeg), uy = std::sin(r.heading_sv_m_deg * kRadPerDeg);
        if (len > 1e-3) {
          ux = (px[seg + 1] - px[seg]) / len;
          uy = (py[seg + 1] - py[seg]) / len;
        }
        r.pos_x_sv_m = x;
        r.pos_y_sv_m = y;
        r.speed_sv = kin.speed_mps[k];
        r.vel_x_sv_m = kin.speed_mps[k] * ux;
        r.vel_y_sv_m = kin.speed_mps[k] * uy;
        r.acc_sv = kin.accel_mps2[k];
        if (kin.hard_manoeuvre[k] != 0) {
          r.extra[kHardManoeuvreColumn] = "1";
          ++report.hard_manoeuvre_rows;
        }
        const std::optional<double> old_s = r.pos_x_sv_f, old_d = r.pos_y_sv_f;
        if (road != nullptr) {
          place_on_road(r, road->to_frenet(x, y, r.heading_sv_m_deg * kRadPerDeg));
        } else if (r.pos_x_sv_f) {
          *r.pos_x_sv_f += ds;  // moved along the path: downtrack, to first order
        }
        if (old_s && r.pos_x_sv_f) {
          move_reference_relative(r, *r.pos_x_sv_f - *old_s, (old_d && r.pos_y_sv_f) ? *r.pos_y_sv_f - *old_d : 0.0);
        }
      }
    }
  }
}

}  // namespace

void move_reference_relative(output::OutputRow& r, double ds, double dd) {
  if (r.distance_sv && r.closest_distance_longitudinal && r.closest_distance_lateral) {
    const double L = *r.closest_distance_longitudinal, D = *r.closest_distance_lateral;
    const double norm = std::hypot(L, D);
    if (norm > 1e-6) *r.distance_sv += (ds * L + dd * D) / norm;
  }
  if (r.closest_distance_longitudinal) *r.closest_distance_longitudinal += ds;
  if (r.closest_distance_lateral) *r.closest_distance_lateral += dd;
}

void validate(const PostprocessConfig& c) { config::throw_if_problems("postprocess config", problems(c)); }

PostprocessResult postprocess(std::span<const output::OutputRow> rows,
                              std::span<const std::string> input_extra_columns, const PostprocessConfig& config,
                              const RoadFrame* road_frame) {
  validate(config);
  PostprocessResult result;
  PostprocessReport& report = result.report;
  report.input_rows = rows.size();
  report.chi2_threshold_map = chi_square_threshold(4, config.filter.false_alarm_rate);
  report.chi2_threshold_frenet = chi_square_threshold(2, config.filter.false_alarm_rate);
  std::vector<Track> tracks = group_tracks(rows, report);
  report.input_tracks = tracks.size();
  report.gap_speed = config.reconstruction.speed == GapSpeed::kGapMean ? "gap_mean" : "ends";
  refine_tracks(tracks, config, road_frame, report);
  const Chains chains = link_pieces(tracks, config, report);
  std::vector<output::OutputRow> out = merge_chains(tracks, chains, config, road_frame, report);
  bound_kinematics(out, config.kinematics, road_frame, report);
  resolve_overlaps(out, config.overlap, report);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.time_ns != b.time_ns ? a.time_ns < b.time_ns : a.id < b.id;
  });
  std::map<std::uint64_t, bool> out_ids;
  for (const auto& r : out) out_ids[r.id] = true;
  report.output_rows = out.size();
  report.output_tracks = out_ids.size();
  result.rows = std::move(out);

  result.extra_columns.assign(input_extra_columns.begin(), input_extra_columns.end());
  for (const char* c : {kOutlierReplacedColumn, kReconstructedColumn, kMergedFromColumn, kHardManoeuvreColumn}) {
    if (std::find(result.extra_columns.begin(), result.extra_columns.end(), c) == result.extra_columns.end()) {
      result.extra_columns.emplace_back(c);
    }
  }
  return result;
}

std::string report_to_json(const PostprocessReport& r) {
  nlohmann::json j;
  j["input_rows"] = r.input_rows;
  j["output_rows"] = r.output_rows;
  j["input_tracks"] = r.input_tracks;
  j["output_tracks"] = r.output_tracks;
  j["bad_input"] = {{"skipped_nonfinite_rows", r.skipped_nonfinite_rows},
                    {"skipped_duplicate_rows", r.skipped_duplicate_rows},
                    {"reordered_rows", r.reordered_rows},
                    {"short_tracks", r.short_tracks},
                    {"short_track_rows", r.short_track_rows}};
  j["noise"] = {{"estimated", r.noise_estimated},
                {"map_position_sigma_m", r.map_noise.position_sigma_m},
                {"map_heading_sigma_deg", r.map_noise.heading_sigma_rad * kDegPerRad},
                {"map_speed_sigma_mps", r.map_noise.speed_sigma_mps},
                {"frenet_s_sigma_m", r.frenet_noise.s_sigma_m},
                {"frenet_d_sigma_m", r.frenet_noise.d_sigma_m},
                {"frenet_speed_sigma_mps", r.frenet_noise.speed_sigma_mps}};
  j["outliers"] = {{"chi2_threshold_map_4dof", r.chi2_threshold_map},
                   {"chi2_threshold_frenet_2dof", r.chi2_threshold_frenet},
                   {"map", r.outliers_map},
                   {"frenet", r.outliers_frenet},
                   {"rows_flagged", r.outlier_rows},
                   {"filter_restarts", r.filter_restarts},
                   {"nis_mean_map", r.nis_mean_map},
                   {"nis_mean_frenet", r.nis_mean_frenet}};
  j["frenet_source"] = r.frenet_source;
  j["road_frame_misses"] = r.road_frame_misses;
  nlohmann::json links = nlohmann::json::array();
  for (const auto& l : r.links) {
    nlohmann::json link = {{"old_id", l.old_id},
                           {"new_id", l.new_id},
                           {"kind", l.reentry ? "reentry" : "fuzzy"},
                           {"gap_s", l.gap_s},
                           {"filled_rows", l.filled_rows},
                           {"id_after", l.id_after}};
    // The predictions of a filled gap, [[time_s, x_m, y_m], ...] in the map frame.
    if (!l.predictions.empty()) {
      nlohmann::json forward = nlohmann::json::array(), backward = nlohmann::json::array();
      for (const GapSample& g : l.predictions) {
        const double t = to_seconds(g.time_ns);
        forward.push_back({t, g.forward_x_m, g.forward_y_m});
        backward.push_back({t, g.backward_x_m, g.backward_y_m});
      }
      link["forward"] = std::move(forward);
      link["backward"] = std::move(backward);
    }
    if (l.reentry) {
      link["cost"] = l.reentry_cost;
      link["margin"] = std::isfinite(l.reentry_margin) ? nlohmann::json(l.reentry_margin) : nlohmann::json(nullptr);
    } else {
      link["theta"] = l.theta;
      link["theta_downtrack"] = l.theta_downtrack;
      link["theta_speed"] = l.theta_speed;
      link["theta_box"] = l.theta_box;
      link["implied_speed_mps"] = l.implied_speed_mps;
    }
    links.push_back(std::move(link));
  }
  j["linking"] = {{"candidates", r.link_candidates},
                  {"rejected_lane", r.rejected_lane},
                  {"rejected_implied_speed", r.rejected_implied_speed},
                  {"rejected_score", r.rejected_score},
                  {"reentry_links", r.reentry_links},
                  {"unfilled_gaps", r.unfilled_gaps},
                  {"links", links}};
  j["reconstructed_rows"] = r.reconstructed_rows;
  j["reconstruction"] = {{"speed", r.gap_speed}};
  j["overlap_rows_dropped"] = r.overlap_rows_dropped;
  j["linked_end_outliers_dropped"] = r.linked_end_outliers_dropped;
  j["birth_speeds_replaced"] = r.birth_speeds_replaced;
  j["overlaps"] = {{"reconstructed_rows_removed", r.overlap_reconstructed_rows_removed},
                   {"measured_rows_removed", r.overlap_measured_rows_removed}};
  j["kinematics"] = {{"spans", r.kinematics_spans},
                     {"bounded_rows", r.kinematics_bounded_rows},
                     {"hard_manoeuvre_rows", r.hard_manoeuvre_rows},
                     {"unconverged_spans", r.kinematics_unconverged_spans},
                     {"max_shift_m", r.kinematics_max_shift_m}};
  return j.dump(2);
}

}  // namespace cooptraj::postprocess
