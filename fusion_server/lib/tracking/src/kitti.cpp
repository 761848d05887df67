#include "cooptraj/tracking/kitti.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>

#include "cooptraj/common/angles.hpp"
#include "cooptraj/common/text.hpp"

namespace cooptraj::tracking::kitti {
namespace {

constexpr double kPi = std::numbers::pi;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

TrackerConfig tuned_tracker_config() {
  TrackerConfig t;
  t.birth_exclusion_m = 0.0;  // one detector, no duplicate boxes from several agents
  t.birth_exclusion_box_m = 0.0;
  t.duplicate_distance_m = 0.0;  // one detector: no duplicate tracks from several agents
  t.motion_model = MotionModel::kConstantVelocity;
  t.association_cost = AssociationCost::kEuclidean;
  t.association_solver = AssociationSolver::kHungarian;
  t.max_distance_m = 3.0;
  t.position_std_m = 0.15;
  t.process_noise.acceleration = 16.0;
  t.min_hits_to_confirm = 3;
  t.startup_confirm_batches = 3;
  t.max_coast_ns = 500 * kNsPerMs;
  t.max_tentative_coast_ns = 200 * kNsPerMs;
  t.resolve_heading_with_velocity = false;
  // Velocities are relative to the moving ego vehicle: a parked car "moves"
  // at the ego's speed, so speed and travel direction say nothing of its size
  // or heading (on: sAMOTA 90.12, MOTP 77.45 instead of 90.14 / 79.19).
  t.vehicle_min_speed_mps = 0.0;
  t.road_vehicle_min_speed_mps = 0.0;
  t.score_smoothing = 1.0;
  // A coasting track's box is a prediction: its score halves every 200 ms
  // unseen, so its rows drop out of the sAMOTA sweep before the seen ones.
  t.coast_score_half_life_ns = 200 * kNsPerMs;
  return t;
}

Eigen::Affine3d Calibration::T_rect_velo() const {
  Eigen::Matrix4d R = Eigen::Matrix4d::Identity();
  R.topLeftCorner<3, 3>() = R0_rect;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRows<3>() = Tr_velo_to_cam;
  Eigen::Affine3d out;
  out.matrix() = R * T;
  return out;
}

Result<Calibration> parse_calibration(std::istream& in) {
  std::map<std::string, std::vector<double>> values;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) erase_utf8_bom(line);
    std::string_view v = trim(line);
    if (v.empty()) continue;
    std::size_t key_end = v.find_first_of(": \t");
    if (key_end == std::string_view::npos) continue;
    std::string key(v.substr(0, key_end));
    v.remove_prefix(key_end);
    if (!v.empty() && v.front() == ':') v.remove_prefix(1);
    std::vector<double> numbers;
    std::istringstream fields{std::string(v)};
    std::string tok;
    bool ok = true;
    while (fields >> tok) {
      double d = 0;
      if (!parse_double(tok, d) || !std::isfinite(d)) {
        ok = false;
        break;
      }
      numbers.push_back(d);
    }
    if (!ok) {
      // Only the keys we use must be clean; other keys may be anything.
      if (key == "R0_rect" || key == "R_rect" || key == "Tr_velo_to_cam" || key == "Tr_velo_cam" || key == "P2") {
        return Status{StatusCode::kInvalidArgument, "line " + std::to_string(line_no) + ": " + key + " has a non-number"};
      }
      continue;
    }
    values[key] = std::move(numbers);
  }
  auto get = [&](std::initializer_list<const char*> names, std::size_t count,
                 const std::vector<double>*& out) -> Status {
    for (const char* n : names) {
      const auto it = values.find(n);
      if (it == values.end()) continue;
      if (it->second.size() != count) {
        return {StatusCode::kInvalidArgument, std::string(n) + " has " + std::to_string(it->second.size()) +
                                                  " numbers, expected " + std::to_string(count)};
      }
      out = &it->second;
      return Status::ok();
    }
    return {StatusCode::kInvalidArgument, std::string("missing ") + *names.begin()};
  };
  Calibration c;
  const std::vector<double>* r0 = nullptr;
  const std::vector<double>* tr = nullptr;
  if (Status s = get({"R0_rect", "R_rect"}, 9, r0); !s) return s;
  if (Status s = get({"Tr_velo_to_cam", "Tr_velo_cam"}, 12, tr); !s) return s;
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) c.R0_rect(r, k) = (*r0)[static_cast<std::size_t>(r * 3 + k)];
    for (int k = 0; k < 4; ++k) c.Tr_velo_to_cam(r, k) = (*tr)[static_cast<std::size_t>(r * 4 + k)];
  }
  if (std::abs(c.T_rect_velo().matrix().determinant()) < 1e-6) {
    return Status{StatusCode::kInvalidArgument, "R0_rect * Tr_velo_to_cam is singular"};
  }
  const std::vector<double>* p2 = nullptr;
  if (get({"P2"}, 12, p2).is_ok()) {
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 4; ++k) c.P2(r, k) = (*p2)[static_cast<std::size_t>(r * 4 + k)];
    }
    c.has_p2 = true;
  }
  return c;
}

Result<PointRcnnDetection> parse_pointrcnn_line(std::string_view line) {
  std::array<double, 15> f{};
  std::size_t n = 0;
  line = trim(line);
  while (true) {
    const std::size_t comma = line.find(',');
    const std::string_view tok = line.substr(0, comma);
    if (n >= f.size()) return Status{StatusCode::kInvalidArgument, "more than 15 fields"};
    if (!parse_double(tok, f[n])) {
      return Status{StatusCode::kInvalidArgument, "field " + std::to_string(n + 1) + " is not a number"};
    }
    if (!std::isfinite(f[n])) {
      return Status{StatusCode::kInvalidArgument, "field " + std::to_string(n + 1) + " is not finite"};
    }
    ++n;
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  if (n != f.size()) {
    return Status{StatusCode::kInvalidArgument, "expected 15 fields, got " + std::to_string(n)};
  }
  if (f[0] < 0 || f[0] > 1e7 || f[0] != std::floor(f[0])) {
    return Status{StatusCode::kInvalidArgument, "frame is not a non-negative integer"};
  }
  if (f[1] != std::floor(f[1]) || std::abs(f[1]) > 1000) {
    return Status{StatusCode::kInvalidArgument, "type is not an integer"};
  }
  PointRcnnDetection d;
  d.frame = static_cast<int>(f[0]);
  d.type = static_cast<int>(f[1]);
  d.x1 = f[2];
  d.y1 = f[3];
  d.x2 = f[4];
  d.y2 = f[5];
  d.score = f[6];
  d.h = f[7];
  d.w = f[8];
  d.l = f[9];
  d.x = f[10];
  d.y = f[11];
  d.z = f[12];
  d.rotation_y = f[13];
  d.alpha = f[14];
  return d;
}

PointRcnnFile parse_pointrcnn(std::istream& in, std::size_t max_errors) {
  PointRcnnFile out;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) erase_utf8_bom(line);
    if (trim(line).empty()) continue;
    ++out.lines;
    Result<PointRcnnDetection> d = parse_pointrcnn_line(line);
    if (!d) {
      ++out.bad_lines;
      if (out.errors.size() < max_errors) {
        out.errors.push_back("line " + std::to_string(line_no) + ": " + d.status().message());
      }
      continue;
    }
    out.detections.push_back(*d);
  }
  return out;
}

const char* type_name(int type) noexcept {
  switch (type) {
    case 1: return "Pedestrian";
    case 2: return "Car";
    case 3: return "Cyclist";
    default: return "DontCare";
  }
}

Detection to_vehicle(const CameraBox& box, const Calibration& calib) {
  const Eigen::Affine3d T_velo_rect = calib.T_rect_velo().inverse();
  const Eigen::Vector3d centre_rect(box.x, box.y - 0.5 * box.h, box.z);
  const Eigen::Vector3d centre = T_velo_rect * centre_rect;
  // Length axis in camera: (cos ry, 0, -sin ry).
  const Eigen::Vector3d axis_rect(std::cos(box.rotation_y), 0.0, -std::sin(box.rotation_y));
  const Eigen::Vector3d axis = T_velo_rect.linear() * axis_rect;
  Detection d;
  d.x = centre.x();
  d.y = centre.y();
  d.z = centre.z();
  d.length = box.l;
  d.width = box.w;
  d.height = box.h;
  d.yaw = std::atan2(axis.y(), axis.x());
  return d;
}

CameraBox to_camera(double x, double y, double z, double length, double width, double height, double yaw,
                    const Calibration& calib) {
  const Eigen::Affine3d T = calib.T_rect_velo();
  const Eigen::Vector3d centre = T * Eigen::Vector3d(x, y, z);
  const Eigen::Vector3d axis = T.linear() * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  CameraBox b;
  b.x = centre.x();
  b.y = centre.y() + 0.5 * height;
  b.z = centre.z();
  b.l = length;
  b.w = width;
  b.h = height;
  b.rotation_y = wrap_angle(std::atan2(-axis.z(), axis.x()));
  return b;
}

double observation_angle(const CameraBox& box) { return wrap_angle(box.rotation_y - std::atan2(box.x, box.z)); }

bool project_to_image(const CameraBox& box, const Calibration& calib, Eigen::Vector4d& bbox) {
  if (!calib.has_p2) return false;
  const double c = std::cos(box.rotation_y), s = std::sin(box.rotation_y);
  double x1 = 1e18, y1 = 1e18, x2 = -1e18, y2 = -1e18;
  for (int i = 0; i < 8; ++i) {
    const double dl = ((i & 1) ? 0.5 : -0.5) * box.l;
    const double dw = ((i & 2) ? 0.5 : -0.5) * box.w;
    const double dh = (i & 4) ? -box.h : 0.0;
    // Object frame (x along length, z across, y down) rotated about camera y.
    const Eigen::Vector4d p(box.x + c * dl + s * dw, box.y + dh, box.z - s * dl + c * dw, 1.0);
    const Eigen::Vector3d q = calib.P2 * p;
    if (!(q.z() > 0.1)) return false;
    x1 = std::min(x1, q.x() / q.z());
    x2 = std::max(x2, q.x() / q.z());
    y1 = std::min(y1, q.y() / q.z());
    y2 = std::max(y2, q.y() / q.z());
  }
  bbox = Eigen::Vector4d(x1, y1, x2, y2);
  return true;
}

std::string format_result_line(int frame, std::uint64_t track_id, std::string_view type, double alpha,
                               const Eigen::Vector4d& bbox, const CameraBox& b, double score) {
  char buf[512];
  const int n = std::snprintf(buf, sizeof(buf),
                              "%d %llu %.*s 0 0 %.6f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.4f %.6f %.6f",
                              frame, static_cast<unsigned long long>(track_id), static_cast<int>(type.size()),
                              type.data(), alpha, bbox[0], bbox[1], bbox[2], bbox[3], b.h, b.w, b.l, b.x, b.y, b.z,
                              b.rotation_y, score);
  return std::string(buf, n > 0 ? static_cast<std::size_t>(std::min<int>(n, sizeof(buf) - 1)) : 0);
}

}  // namespace cooptraj::tracking::kitti
