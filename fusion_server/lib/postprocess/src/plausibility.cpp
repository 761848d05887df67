#include "cooptraj/postprocess/plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <vector>

#include "cooptraj/common/oriented_box.hpp"

namespace cooptraj::postprocess {

namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

double seconds_between(TimestampNs a, TimestampNs b) { return static_cast<double>(b - a) * 1e-9; }

/// One track's span without a step longer than max_step_s: its rows in time order.
void measure_span(std::span<const output::OutputRow* const> span, const PlausibilityConfig& c, Plausibility& p,
                  std::vector<double>& speed_errors) {
  const std::size_t n = span.size();
  for (std::size_t k = 1; k < n; ++k) {
    const auto& a = *span[k - 1];
    const auto& b = *span[k];
    const double dt = seconds_between(a.time_ns, b.time_ns);
    const double moved = std::hypot(b.pos_x_sv_m - a.pos_x_sv_m, b.pos_y_sv_m - a.pos_y_sv_m) / dt;
    speed_errors.push_back(0.5 * (a.speed_sv + b.speed_sv) - moved);
  }
  if (n < 3) return;
  p.duration_s += seconds_between(span.front()->time_ns, span.back()->time_ns);
  std::vector<double> accel(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    accel[k] =
        (span[k + 1]->speed_sv - span[k - 1]->speed_sv) / seconds_between(span[k - 1]->time_ns, span[k + 1]->time_ns);
    ++p.accel_samples;
    if (accel[k] < c.min_accel_mps2 || accel[k] > c.max_accel_mps2) ++p.accel_out_of_range;
  }
  int last_sign = 0;
  for (std::size_t k = 1; k + 2 < n; ++k) {
    const double jerk = (accel[k + 1] - accel[k]) / seconds_between(span[k]->time_ns, span[k + 1]->time_ns);
    ++p.jerk_samples;
    if (std::abs(jerk) > c.max_jerk_mps3) ++p.jerk_beyond;
    if (std::abs(jerk) > c.jerk_sign_deadband_mps3) {
      const int sign = jerk > 0 ? 1 : -1;
      if (last_sign != 0 && sign != last_sign) ++p.jerk_sign_inversions;
      last_sign = sign;
    }
  }
}

OrientedBox2D footprint(const output::OutputRow& r) {
  return {r.pos_x_sv_m, r.pos_y_sv_m, r.dim_x_sv, r.dim_y_sv, r.heading_sv_m_deg * kRadPerDeg};
}

}  // namespace

Plausibility measure_plausibility(std::span<const output::OutputRow> rows, const PlausibilityConfig& c) {
  Plausibility p;
  p.rows = rows.size();
  std::map<std::uint64_t, std::vector<const output::OutputRow*>> tracks;
  std::map<TimestampNs, std::vector<const output::OutputRow*>> instants;
  for (const auto& r : rows) {
    tracks[r.id].push_back(&r);
    instants[r.time_ns].push_back(&r);
  }
  std::vector<double> speed_errors;
  for (auto& [id, track] : tracks) {
    std::sort(track.begin(), track.end(), [](const auto* a, const auto* b) { return a->time_ns < b->time_ns; });
    std::size_t begin = 0;
    for (std::size_t k = 1; k <= track.size(); ++k) {
      const bool split = k == track.size() ||
                         seconds_between(track[k - 1]->time_ns, track[k]->time_ns) > c.max_step_s ||
                         track[k]->time_ns <= track[k - 1]->time_ns;
      if (!split) continue;
      measure_span(std::span(track).subspan(begin, k - begin), c, p, speed_errors);
      begin = k;
    }
  }
  if (!speed_errors.empty()) {
    double sum = 0;
    for (const double e : speed_errors) sum += e * e;
    p.speed_consistency_rms_mps = std::sqrt(sum / static_cast<double>(speed_errors.size()));
    for (double& e : speed_errors) e = std::abs(e);
    const auto at =
        speed_errors.begin() + static_cast<std::ptrdiff_t>(0.95 * static_cast<double>(speed_errors.size() - 1));
    std::nth_element(speed_errors.begin(), at, speed_errors.end());
    p.speed_consistency_p95_mps = *at;
  }
  for (const auto& [t, at] : instants) {
    if (at.size() < 2) continue;
    ++p.instants;
    std::vector<bool> in_overlap(at.size(), false);
    for (std::size_t i = 0; i < at.size(); ++i) {
      for (std::size_t j = i + 1; j < at.size(); ++j) {
        const double reach =
            0.5 * (std::hypot(at[i]->dim_x_sv, at[i]->dim_y_sv) + std::hypot(at[j]->dim_x_sv, at[j]->dim_y_sv));
        if (std::hypot(at[i]->pos_x_sv_m - at[j]->pos_x_sv_m, at[i]->pos_y_sv_m - at[j]->pos_y_sv_m) > reach) continue;
        if (iou_bev(footprint(*at[i]), footprint(*at[j])) <= c.overlap_iou) continue;
        ++p.overlapping_pairs;
        in_overlap[i] = in_overlap[j] = true;
      }
    }
    p.rows_in_overlaps += static_cast<std::size_t>(std::count(in_overlap.begin(), in_overlap.end(), true));
  }
  return p;
}

std::string plausibility_summary(const Plausibility& p, const PlausibilityConfig& c) {
  char line[320];
  std::snprintf(line, sizeof line,
                "jerk beyond %g m/s^3 %.2f %%, acceleration outside [%g, %g] m/s^2 %.2f %%, %.2f jerk sign "
                "inversions/s, speed vs positions RMS %.2f m/s, %zu overlapping pairs",
                c.max_jerk_mps3, 100 * p.jerk_beyond_share(), c.min_accel_mps2, c.max_accel_mps2,
                100 * p.accel_out_of_range_share(), p.jerk_sign_inversions_per_s(), p.speed_consistency_rms_mps,
                p.overlapping_pairs);
  return line;
}

std::string plausibility_to_json(const Plausibility& p, const PlausibilityConfig& c) {
  nlohmann::ordered_json j;
  j["rows"] = p.rows;
  j["accel_samples"] = p.accel_samples;
  j["accel_out_of_range"] = p.accel_out_of_range;
  j["accel_out_of_range_share"] = p.accel_out_of_range_share();
  j["jerk_samples"] = p.jerk_samples;
  j["jerk_beyond"] = p.jerk_beyond;
  j["jerk_beyond_share"] = p.jerk_beyond_share();
  j["jerk_sign_inversions"] = p.jerk_sign_inversions;
  j["jerk_sign_inversions_per_s"] = p.jerk_sign_inversions_per_s();
  j["duration_s"] = p.duration_s;
  j["speed_consistency_rms_mps"] = p.speed_consistency_rms_mps;
  j["speed_consistency_p95_mps"] = p.speed_consistency_p95_mps;
  j["instants"] = p.instants;
  j["overlapping_pairs"] = p.overlapping_pairs;
  j["rows_in_overlaps"] = p.rows_in_overlaps;
  j["bounds"] = {{"max_jerk_mps3", c.max_jerk_mps3},
                 {"accel_range_mps2", {c.min_accel_mps2, c.max_accel_mps2}},
                 {"jerk_sign_deadband_mps3", c.jerk_sign_deadband_mps3},
                 {"max_step_s", c.max_step_s},
                 {"overlap_iou", c.overlap_iou}};
  return j.dump();
}

}  // namespace cooptraj::postprocess
