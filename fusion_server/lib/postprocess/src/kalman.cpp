// Kalman filtering with chi-square outlier rejection and RTS smoothing
// (paper eqs. innovation, statistics variable, chi square condition).

#include "cooptraj/postprocess/kalman.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <numbers>
#include <string>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::postprocess {

double chi_square_threshold(int dof, double false_alarm_rate) {
  if (dof < 1) throw ConfigError("chi-square threshold: degrees of freedom must be >= 1, got " + std::to_string(dof));
  if (!(false_alarm_rate > 0.0 && false_alarm_rate < 1.0)) {
    throw ConfigError("chi-square threshold: false-alarm rate must be in (0, 1), got " +
                      std::to_string(false_alarm_rate));
  }
  const boost::math::chi_squared_distribution<double> dist(static_cast<double>(dof));
  return boost::math::quantile(boost::math::complement(dist, false_alarm_rate));
}

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), mid));
  }
  return m;
}

}  // namespace

std::optional<double> robust_sigma(std::vector<double> values) {
  if (values.size() < 8) return std::nullopt;
  const double med = median_of(values);
  std::vector<double> dev(values.size());
  for (std::size_t i = 0; i < dev.size(); ++i) dev[i] = std::abs(values[i] - med);
  const double sigma_mad = 1.4826 * median_of(dev);
  if (!(sigma_mad > 0)) return 0.0;
  // One reweighting step: the RMS within 3 sigma, corrected for the
  // truncation (variance of a normal truncated at +-3 sigma: 0.9733).
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < dev.size(); ++i) {
    if (dev[i] <= 3.0 * sigma_mad) {
      sum += dev[i] * dev[i];
      ++n;
    }
  }
  return std::sqrt(sum / static_cast<double>(n) / 0.9733);
}

std::optional<double> sigma_from_95th_percentile(std::vector<double> values) {
  if (values.size() < 8) return std::nullopt;
  const double med = median_of(values);
  for (double& v : values) v = std::abs(v - med);
  const auto k = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(values.size()))) - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k] / 1.959964;
}

std::optional<double> robust_sigma_from_second_differences(std::vector<double> second_differences) {
  // Isolated outliers inflate the MAD (each hits three differences); the reweighting does not.
  const auto sigma_diff = robust_sigma(std::move(second_differences));
  if (!sigma_diff) return std::nullopt;
  return *sigma_diff / std::sqrt(6.0);
}

void append_motion_residuals(std::span<const TimestampNs> times_ns, std::span<const double> x,
                             std::span<const double> y, std::span<const double> heading_rad,
                             std::span<const double> speed, std::size_t h, double min_span_s, double min_chord_m,
                             MotionResiduals& out) {
  const std::size_t n = std::min({times_ns.size(), x.size(), y.size(), heading_rad.size(), speed.size()});
  if (h == 0) return;
  for (std::size_t k = h; k + h < n; ++k) {
    const double span_s = to_seconds(times_ns[k + h] - times_ns[k - h]);
    if (span_s < min_span_s) continue;
    const double dx = x[k + h] - x[k - h], dy = y[k + h] - y[k - h];
    const double chord = std::hypot(dx, dy);
    out.speed_mps.push_back(speed[k] - chord / span_s);
    out.span_s.push_back(span_s);
    if (chord >= min_chord_m) {
      out.heading_rad.push_back(wrap_angle(heading_rad[k] - std::atan2(dy, dx)));
      out.chord_m.push_back(chord);
    }
  }
}

void append_second_differences(std::span<const TimestampNs> times_ns, std::span<const double> values,
                               std::vector<double>& out) {
  const std::size_t n = std::min(times_ns.size(), values.size());
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const auto dt1 = static_cast<double>(times_ns[k] - times_ns[k - 1]);
    const auto dt2 = static_cast<double>(times_ns[k + 1] - times_ns[k]);
    if (dt1 <= 0 || dt2 <= 0 || std::abs(dt1 - dt2) > 0.01 * dt1) continue;
    out.push_back(values[k + 1] - 2.0 * values[k] + values[k - 1]);
  }
}

std::vector<double> unwrap_angles(std::span<const double> angles_rad) {
  std::vector<double> out(angles_rad.begin(), angles_rad.end());
  for (std::size_t k = 1; k < out.size(); ++k) out[k] = out[k - 1] + wrap_angle(out[k] - out[k - 1]);
  return out;
}

namespace {

/// The generic extended Kalman filter + chi-square test + RTS smoother. A
/// Model provides: N, M; predict(x, dt, F&) -> x; process_noise(x, dt);
/// measurement(x) -> h(x) (linear, H constant); H(); residual(z, hx);
/// initial(k, window) -> (x, P).
template <typename Model>
struct FilterRun {
  static constexpr int N = Model::N;
  static constexpr int M = Model::M;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using MVec = Eigen::Matrix<double, M, 1>;
  using MMat = Eigen::Matrix<double, M, M>;

  std::vector<Vec> smoothed;
  std::vector<bool> outlier;
  std::vector<double> lambda;
  std::size_t restarts = 0;
  double nis_sum = 0;
  std::size_t nis_count = 0;

  void run(const Model& model, std::span<const TimestampNs> t, std::span<const MVec> z, const MMat& R,
           double threshold, const FilterConfig& config) {
    const std::size_t n = z.size();
    std::vector<Vec> x_pred(n), x_filt(n);
    std::vector<Mat> P_pred(n), P_filt(n), F(n, Mat::Identity());
    std::vector<bool> segment_start(n, false);
    outlier.assign(n, false);
    lambda.assign(n, 0.0);
    const auto H = model.H();
    const std::size_t max_rejections = std::max<std::size_t>(config.max_consecutive_rejections, 1);

    std::size_t consecutive = 0;
    std::ptrdiff_t last_forced = -1;
    bool forced = false;
    for (std::size_t k = 0; k < n; ++k) {
      if (k == 0 || forced) {
        auto [x0, P0] = model.initial(k);
        x_pred[k] = x0;
        P_pred[k] = P0;
        F[k] = Mat::Identity();
        segment_start[k] = true;
      } else {
        const double dt = to_seconds(t[k] - t[k - 1]);
        Mat Fk;
        x_pred[k] = model.predict(x_filt[k - 1], dt, Fk);
        F[k] = Fk;
        P_pred[k] = Fk * P_filt[k - 1] * Fk.transpose() + model.process_noise(x_filt[k - 1], dt);
      }
      // Innovation (eq. innovation) and its covariance A_k.
      const MVec innovation = model.residual(z[k], H * x_pred[k]);
      const MMat A = H * P_pred[k] * H.transpose() + R;
      const Eigen::LDLT<MMat> A_ldlt(A);
      const double lam = innovation.dot(A_ldlt.solve(innovation));  // eq. statistics variable
      lambda[k] = lam;
      const bool reject = !forced && !(lam < threshold);            // eq. chi square condition
      if (reject) {
        // Outlier: the measurement is isolated, the state is the prediction.
        outlier[k] = true;
        x_filt[k] = x_pred[k];
        P_filt[k] = P_pred[k];
        ++consecutive;
        if (consecutive >= max_rejections) {
          const auto first = static_cast<std::ptrdiff_t>(k + 1 - consecutive);
          if (first > last_forced) {
            // The model lost the object (a manoeuvre it cannot follow, or a
            // bad start): restart at the first rejected sample, accepting it.
            last_forced = first;
            for (std::size_t j = static_cast<std::size_t>(first); j <= k; ++j) outlier[j] = false;
            k = static_cast<std::size_t>(first) - 1;  // loop increments to `first`
            forced = true;
            consecutive = 0;
            ++restarts;
            continue;
          }
        }
      } else {
        if (!forced) {
          nis_sum += lam;
          ++nis_count;
        }
        const Eigen::Matrix<double, N, M> K = A_ldlt.solve(H * P_pred[k]).transpose();
        x_filt[k] = x_pred[k] + K * innovation;
        const Mat I_KH = Mat::Identity() - K * H;
        P_filt[k] = I_KH * P_pred[k] * I_KH.transpose() + K * R * K.transpose();  // Joseph form
        consecutive = 0;
      }
      forced = false;
    }

    // Backward Rauch-Tung-Striebel pass, never across a restart.
    smoothed = x_filt;
    if (!config.smooth) return;
    for (std::size_t k = n - 1; k-- > 0;) {
      if (segment_start[k + 1]) continue;
      const Mat C = P_filt[k] * F[k + 1].transpose() * P_pred[k + 1].ldlt().solve(Mat::Identity());
      smoothed[k] = x_filt[k] + C * model.state_difference(smoothed[k + 1], x_pred[k + 1]);
    }
  }
};

Eigen::Matrix3d jerk_chain(double dt, double q) {
  const double dt2 = dt * dt, dt3 = dt2 * dt, dt4 = dt3 * dt, dt5 = dt4 * dt;
  Eigen::Matrix3d Q;
  Q << dt5 / 20, dt4 / 8, dt3 / 6, dt4 / 8, dt3 / 3, dt2 / 2, dt3 / 6, dt2 / 2, dt;
  return q * q * Q;
}

Eigen::Matrix2d rate_chain(double dt, double q) {
  Eigen::Matrix2d Q;
  Q << dt * dt * dt / 3, dt * dt / 2, dt * dt / 2, dt;
  return q * q * Q;
}

/// Robust start state over a window: samples moved to the start time with
/// their own speed, then the per-component median (tolerates a minority of outliers).
template <typename GetPos>
double median_back_propagated(std::size_t k, std::size_t end, GetPos get) {
  std::vector<double> v;
  for (std::size_t j = k; j < end; ++j) v.push_back(get(j));
  return median_of(std::move(v));
}

// ---------------------------------------------------------------- CTRA ----

struct CtraModel {
  static constexpr int N = 6;  // x, y, phi, v, a, omega
  static constexpr int M = 4;  // x, y, phi, v
  using Vec = Eigen::Matrix<double, 6, 1>;
  using Mat = Eigen::Matrix<double, 6, 6>;
  using MVec = Eigen::Matrix<double, 4, 1>;

  std::span<const MapMeasurement> meas;
  std::vector<double> heading_unwrapped;
  MapNoise noise;
  FilterConfig config;

  static Vec f(const Vec& s, double dt) {
    const double x = s(0), y = s(1), phi = s(2), v = s(3), a = s(4), w = s(5);
    const double v1 = v + a * dt;
    const double phi1 = phi + w * dt;
    Vec out = s;
    if (std::abs(w) > 1e-3) {
      out(0) = x + (v1 * w * std::sin(phi1) - v * w * std::sin(phi) + a * (std::cos(phi1) - std::cos(phi))) / (w * w);
      out(1) = y + (-v1 * w * std::cos(phi1) + v * w * std::cos(phi) + a * (std::sin(phi1) - std::sin(phi))) / (w * w);
    } else {
      const double dist = v * dt + 0.5 * a * dt * dt;
      const double mid = phi + 0.5 * w * dt;
      out(0) = x + dist * std::cos(mid);
      out(1) = y + dist * std::sin(mid);
    }
    out(2) = phi1;
    out(3) = v1;
    return out;
  }

  Vec predict(const Vec& s, double dt, Mat& F) const {
    const Vec fx = f(s, dt);
    for (int i = 0; i < N; ++i) {
      const double h = 1e-5 * std::max(1.0, std::abs(s(i)));
      Vec sp = s, sm = s;
      sp(i) += h;
      sm(i) -= h;
      F.col(i) = (f(sp, dt) - f(sm, dt)) / (2 * h);
    }
    return fx;
  }

  Mat process_noise(const Vec& s, double dt) const {
    Mat Q = Mat::Zero();
    const Eigen::Matrix3d J = jerk_chain(dt, config.jerk_sigma_mps3);
    const Eigen::Vector2d u(std::cos(s(2)), std::sin(s(2)));
    // Along-heading position, speed, acceleration driven by jerk.
    Q.block<2, 2>(0, 0) = J(0, 0) * u * u.transpose();
    Q.block<2, 1>(0, 3) = J(0, 1) * u;
    Q.block<2, 1>(0, 4) = J(0, 2) * u;
    Q.block<1, 2>(3, 0) = J(1, 0) * u.transpose();
    Q.block<1, 2>(4, 0) = J(2, 0) * u.transpose();
    Q(3, 3) = J(1, 1);
    Q(3, 4) = Q(4, 3) = J(1, 2);
    Q(4, 4) = J(2, 2);
    // Heading and turn rate driven by yaw acceleration.
    const Eigen::Matrix2d W = rate_chain(dt, config.yaw_accel_sigma_radps2);
    Q(2, 2) = W(0, 0);
    Q(2, 5) = Q(5, 2) = W(0, 1);
    Q(5, 5) = W(1, 1);
    return Q;
  }

  static Eigen::Matrix<double, 4, 6> H() {
    Eigen::Matrix<double, 4, 6> h = Eigen::Matrix<double, 4, 6>::Zero();
    h(0, 0) = h(1, 1) = h(2, 2) = h(3, 3) = 1;
    return h;
  }
  static MVec residual(const MVec& z, const MVec& hx) {
    MVec r = z - hx;
    r(2) = wrap_angle(r(2));
    return r;
  }
  static Vec state_difference(const Vec& a, const Vec& b) {
    Vec d = a - b;
    d(2) = wrap_angle(d(2));
    return d;
  }

  std::pair<Vec, Mat> initial(std::size_t k) const {
    const std::size_t end = std::min(meas.size(), k + std::max<std::size_t>(config.init_window, 1));
    const TimestampNs t0 = meas[k].time_ns;
    auto back = [&](std::size_t j, int axis) {
      const double dt = to_seconds(meas[j].time_ns - t0);
      const double trig = axis == 0 ? std::cos(meas[j].heading_rad) : std::sin(meas[j].heading_rad);
      return (axis == 0 ? meas[j].x_m : meas[j].y_m) - meas[j].speed_mps * trig * dt;
    };
    Vec x0 = Vec::Zero();
    x0(0) = median_back_propagated(k, end, [&](std::size_t j) { return back(j, 0); });
    x0(1) = median_back_propagated(k, end, [&](std::size_t j) { return back(j, 1); });
    // Heading: median of the window's unwrapped headings, moved to the branch of sample k.
    const double h_med = median_back_propagated(k, end, [&](std::size_t j) { return heading_unwrapped[j]; });
    x0(2) = meas[k].heading_rad + wrap_angle(h_med - meas[k].heading_rad);
    x0(3) = median_back_propagated(k, end, [&](std::size_t j) { return meas[j].speed_mps; });
    Mat P0 = Mat::Zero();
    const double sp = 2 * noise.position_sigma_m, sh = 2 * noise.heading_sigma_rad, sv = 2 * noise.speed_sigma_mps;
    P0.diagonal() << sp * sp, sp * sp, sh * sh, sv * sv, 1.0, 0.05 * 0.05;
    return {x0, P0};
  }
};

// ----------------------------------------------------- Frenet long / lat ----

struct LongitudinalModel {
  static constexpr int N = 3;  // s, v, a
  static constexpr int M = 2;  // s, v
  using Vec = Eigen::Matrix<double, 3, 1>;
  using Mat = Eigen::Matrix<double, 3, 3>;
  using MVec = Eigen::Matrix<double, 2, 1>;

  std::span<const FrenetMeasurement> meas;
  FrenetNoise noise;
  FilterConfig config;

  static Vec predict(const Vec& s, double dt, Mat& F) {
    F << 1, dt, 0.5 * dt * dt, 0, 1, dt, 0, 0, 1;
    return F * s;
  }
  Mat process_noise(const Vec& /*s*/, double dt) const { return jerk_chain(dt, config.jerk_sigma_mps3); }
  static Eigen::Matrix<double, 2, 3> H() {
    Eigen::Matrix<double, 2, 3> h;
    h << 1, 0, 0, 0, 1, 0;
    return h;
  }
  static MVec residual(const MVec& z, const MVec& hx) { return z - hx; }
  static Vec state_difference(const Vec& a, const Vec& b) { return a - b; }
  std::pair<Vec, Mat> initial(std::size_t k) const {
    const std::size_t end = std::min(meas.size(), k + std::max<std::size_t>(config.init_window, 1));
    const TimestampNs t0 = meas[k].time_ns;
    Vec x0 = Vec::Zero();
    x0(0) = median_back_propagated(
        k, end, [&](std::size_t j) { return meas[j].s_m - meas[j].speed_mps * to_seconds(meas[j].time_ns - t0); });
    x0(1) = median_back_propagated(k, end, [&](std::size_t j) { return meas[j].speed_mps; });
    Mat P0 = Mat::Zero();
    const double ss = 2 * noise.s_sigma_m, sv = 2 * noise.speed_sigma_mps;
    P0.diagonal() << ss * ss, sv * sv, 1.0;
    return {x0, P0};
  }
};

struct LateralModel {
  static constexpr int N = 2;  // d, d_dot
  static constexpr int M = 1;  // d
  using Vec = Eigen::Matrix<double, 2, 1>;
  using Mat = Eigen::Matrix<double, 2, 2>;
  using MVec = Eigen::Matrix<double, 1, 1>;

  std::span<const FrenetMeasurement> meas;
  FrenetNoise noise;
  FilterConfig config;

  static Vec predict(const Vec& s, double dt, Mat& F) {
    F << 1, dt, 0, 1;
    return F * s;
  }
  Mat process_noise(const Vec& /*s*/, double dt) const { return rate_chain(dt, config.lateral_accel_sigma_mps2); }
  static Eigen::Matrix<double, 1, 2> H() { return {1.0, 0.0}; }
  static MVec residual(const MVec& z, const MVec& hx) { return z - hx; }
  static Vec state_difference(const Vec& a, const Vec& b) { return a - b; }
  std::pair<Vec, Mat> initial(std::size_t k) const {
    const std::size_t end = std::min(meas.size(), k + std::max<std::size_t>(config.init_window, 1));
    Vec x0 = Vec::Zero();
    x0(0) = median_back_propagated(k, end, [&](std::size_t j) { return *meas[j].d_m; });
    Mat P0 = Mat::Zero();
    const double sd = 2 * noise.d_sigma_m;
    P0.diagonal() << sd * sd, 0.5 * 0.5;
    return {x0, P0};
  }
};

}  // namespace

TrackFilterResult<MapState> smooth_map_track(std::span<const MapMeasurement> measurements, const MapNoise& noise,
                                             const FilterConfig& config) {
  TrackFilterResult<MapState> result;
  if (measurements.empty()) return result;
  CtraModel model{measurements, {}, noise, config};
  std::vector<double> headings;
  headings.reserve(measurements.size());
  for (const auto& m : measurements) headings.push_back(m.heading_rad);
  model.heading_unwrapped = unwrap_angles(headings);

  std::vector<TimestampNs> t;
  std::vector<CtraModel::MVec> z;
  for (std::size_t k = 0; k < measurements.size(); ++k) {
    t.push_back(measurements[k].time_ns);
    z.emplace_back(measurements[k].x_m, measurements[k].y_m, model.heading_unwrapped[k], measurements[k].speed_mps);
  }
  Eigen::Matrix4d R = Eigen::Matrix4d::Zero();
  R.diagonal() << noise.position_sigma_m * noise.position_sigma_m, noise.position_sigma_m * noise.position_sigma_m,
      noise.heading_sigma_rad * noise.heading_sigma_rad, noise.speed_sigma_mps * noise.speed_sigma_mps;
  FilterRun<CtraModel> run;
  run.run(model, t, z, R, chi_square_threshold(4, config.false_alarm_rate), config);

  result.states.reserve(run.smoothed.size());
  for (const auto& s : run.smoothed) result.states.push_back({s(0), s(1), s(2), s(3), s(4), s(5)});
  // One continuous heading branch along the track (the restarts may pick another).
  for (std::size_t k = 1; k < result.states.size(); ++k) {
    auto& h = result.states[k].heading_rad;
    h = result.states[k - 1].heading_rad + wrap_angle(h - result.states[k - 1].heading_rad);
  }
  result.outlier = std::move(run.outlier);
  result.lambda = std::move(run.lambda);
  result.restarts = run.restarts;
  result.nis_sum = run.nis_sum;
  result.nis_count = run.nis_count;
  return result;
}

TrackFilterResult<FrenetState> smooth_frenet_track(std::span<const FrenetMeasurement> measurements,
                                                   const FrenetNoise& noise, const FilterConfig& config) {
  TrackFilterResult<FrenetState> result;
  if (measurements.empty()) return result;
  std::vector<TimestampNs> t;
  std::vector<LongitudinalModel::MVec> z_long;
  std::vector<LateralModel::MVec> z_lat;
  bool all_d = true;
  for (const auto& m : measurements) {
    t.push_back(m.time_ns);
    z_long.emplace_back(m.s_m, m.speed_mps);
    all_d = all_d && m.d_m.has_value();
    z_lat.emplace_back(LateralModel::MVec::Constant(m.d_m.value_or(0.0)));
  }
  Eigen::Matrix2d R_long = Eigen::Matrix2d::Zero();
  R_long.diagonal() << noise.s_sigma_m * noise.s_sigma_m, noise.speed_sigma_mps * noise.speed_sigma_mps;
  FilterRun<LongitudinalModel> lon;
  lon.run(LongitudinalModel{measurements, noise, config}, t, z_long, R_long,
          chi_square_threshold(2, config.false_alarm_rate), config);

  result.states.resize(measurements.size());
  result.outlier = lon.outlier;
  result.lambda = lon.lambda;
  result.restarts = lon.restarts;
  result.nis_sum = lon.nis_sum;
  result.nis_count = lon.nis_count;
  for (std::size_t k = 0; k < measurements.size(); ++k) {
    result.states[k].s_m = lon.smoothed[k](0);
    result.states[k].speed_mps = lon.smoothed[k](1);
    result.states[k].accel_mps2 = lon.smoothed[k](2);
  }
  if (all_d) {
    const LateralModel::MVec::PlainObject R_lat = LateralModel::MVec::Constant(noise.d_sigma_m * noise.d_sigma_m);
    FilterRun<LateralModel> lat;
    lat.run(LateralModel{measurements, noise, config}, t, z_lat, Eigen::Matrix<double, 1, 1>(R_lat(0)),
            chi_square_threshold(1, config.false_alarm_rate), config);
    for (std::size_t k = 0; k < measurements.size(); ++k) {
      result.states[k].d_m = lat.smoothed[k](0);
      result.states[k].d_rate_mps = lat.smoothed[k](1);
      result.outlier[k] = result.outlier[k] || lat.outlier[k];
    }
    result.restarts += lat.restarts;
  }
  return result;
}

}  // namespace cooptraj::postprocess
