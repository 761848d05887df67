// VLP-32C simulation: ray casting into a SceneSnapshot and packet encoding.

#include "cooptraj/sim/lidar_sim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr std::int64_t kNsPerHour = 3'600'000'000'000;
constexpr std::size_t kLasers = 32;
constexpr std::size_t kBlockBytes = 100;
constexpr std::uint8_t kModeStrongest = 0x37;

/// floor(a / b) for b > 0.
std::int64_t floor_div(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
/// ceil(a / b) for b > 0.
std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return -floor_div(-a, b); }

void put_u16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>((v >> 8) & 0xFF);
}
void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

bool finite3(const Eigen::Vector3d& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

bool box_valid(const SceneBox& b) {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  return finite3(b.centre_m) && finite3(b.velocity_mps) && std::isfinite(b.yaw_rad) &&
         std::isfinite(b.yaw_rate_radps) && positive(b.length_m) && positive(b.width_m) && positive(b.height_m) &&
         static_cast<std::size_t>(b.surface) < kSurfaceCount;
}

bool motion_valid(const RigidMotion& m) {
  return m.T_map_body.matrix().allFinite() && finite3(m.velocity_mps) && finite3(m.angular_velocity_radps);
}

bool ground_valid(const GroundPlane& g) {
  return std::isfinite(g.origin_m.x()) && std::isfinite(g.origin_m.y()) && std::isfinite(g.z0_m) &&
         std::isfinite(g.gradient.x()) && std::isfinite(g.gradient.y());
}

}  // namespace

std::array<SurfaceResponse, kSurfaceCount> default_surface_table() {
  std::array<SurfaceResponse, kSurfaceCount> t{};
  t[static_cast<std::size_t>(Surface::kAsphalt)] = {0.12, 12.0, false};
  t[static_cast<std::size_t>(Surface::kGravel)] = {0.25, 25.0, false};
  t[static_cast<std::size_t>(Surface::kPaint)] = {0.50, 50.0, false};
  t[static_cast<std::size_t>(Surface::kPlate)] = {0.90, 230.0, true};
  t[static_cast<std::size_t>(Surface::kVegetation)] = {0.35, 35.0, false};
  t[static_cast<std::size_t>(Surface::kConcrete)] = {0.40, 40.0, false};
  t[static_cast<std::size_t>(Surface::kMetal)] = {0.60, 60.0, false};
  return t;
}

std::uint32_t RotationOutput::returns_of(ObjectId id) const noexcept {
  const auto it = std::lower_bound(hits_per_object.begin(), hits_per_object.end(), id,
                                   [](const std::pair<ObjectId, std::uint32_t>& e, ObjectId v) { return e.first < v; });
  return it != hits_per_object.end() && it->first == id ? it->second : 0U;
}

/// A box as the rays see it during one call: state at the index time.
struct LidarSimulator::IndexedBox {
  double cx, cy, cz;        ///< centre at ref_ns [m]
  double vx, vy, vz;        ///< [m/s]
  double yaw_ref;           ///< yaw at ref_ns [rad]
  double cos_yaw, sin_yaw;  ///< of yaw_ref
  double yaw_rate;          ///< [rad/s]
  double hl, hw, hh;        ///< half extents [m]
  double radius_sq;         ///< squared bounding-sphere radius [m^2]
  double near_m;            ///< no hit of this box lies nearer along any ray [m]
  Surface surface;
};

/// Boxes bucketed by the map azimuth interval they subtend (CSR layout).
struct LidarSimulator::Index {
  TimestampNs ref_ns = 0;
  double bucket_rad = 0.0;
  std::size_t n_buckets = 0;
  std::vector<IndexedBox> boxes;
  std::vector<ObjectId> ids;           ///< by box slot
  std::vector<std::uint32_t> always;   ///< slots every ray tests (sensor inside the widened circle)
  std::vector<std::uint32_t> offsets;  ///< bucket b holds entries[offsets[b] .. offsets[b+1])
  std::vector<std::uint32_t> entries;  ///< slots, each bucket sorted by near_m
  bool have_ground = false;
};

/// The first surface along one ray.
struct LidarSimulator::Hit {
  double t_m = 0.0;  ///< distance along the beam [m]
  double cos_incidence = 1.0;
  std::int64_t slot = -1;  ///< box slot, -1 = ground, -2 = none
  Surface surface = Surface::kAsphalt;
};

LidarSimulator::LidarSimulator(const LidarSimConfig& config, lidar::Calibration calibration, std::uint64_t seed)
    : config_(config), calibration_(std::move(calibration)), rng_(seed) {
  if (config_.model != lidar::VelodyneModel::kVlp32c) {
    throw ConfigError(std::string("lidar simulator: only vlp32c is simulated, not ") + lidar::to_string(config_.model));
  }
  if (calibration_.lasers.size() != kLasers) {
    throw ConfigError("lidar simulator: calibration has " + std::to_string(calibration_.lasers.size()) +
                      " lasers, a vlp32c has 32");
  }
  if (!(calibration_.distance_resolution_m > 0.0))
    throw ConfigError("lidar simulator: distance resolution must be positive");
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(config_.rpm, 300.0, 1200.0)) throw ConfigError("lidar simulator: rpm must be within 300..1200");
  if (!in(config_.initial_azimuth_deg, 0.0, 360.0))
    throw ConfigError("lidar simulator: initial_azimuth_deg must be within [0, 360]");
  if (!(in(config_.min_range_m, 0.0, 1e4) && in(config_.max_range_m, 0.0, 1e4) &&
        config_.max_range_m > config_.min_range_m)) {
    throw ConfigError("lidar simulator: ranges must satisfy 0 <= min_range_m < max_range_m");
  }
  const double max_encodable_m = 65535.0 * calibration_.distance_resolution_m;
  if (config_.max_range_m > max_encodable_m) {
    throw ConfigError("lidar simulator: max_range_m exceeds the packet's " + std::to_string(max_encodable_m) + " m");
  }
  if (!(in(config_.reference_reflectivity, 1e-6, 1.0)))
    throw ConfigError("lidar simulator: reference_reflectivity must be within (0, 1]");
  if (!(in(config_.fade_width_fraction, 1e-6, 10.0)))
    throw ConfigError("lidar simulator: fade_width_fraction must be positive");
  if (!in(config_.range_noise_sigma_m, 0.0, 10.0))
    throw ConfigError("lidar simulator: range_noise_sigma_m must be within 0..10 m");
  if (!(in(config_.drop_probability, 0.0, 1.0) && config_.drop_probability < 1.0)) {
    throw ConfigError("lidar simulator: drop_probability must be within [0, 1)");
  }
  if (!in(config_.incidence_weight, 0.0, 1.0))
    throw ConfigError("lidar simulator: incidence_weight must be within [0, 1]");
  if (!(in(config_.intensity_range_decay_m, 1e-3, 1e9)))
    throw ConfigError("lidar simulator: intensity_range_decay_m must be positive");
  if (!(in(config_.index_bucket_deg, 0.01, 90.0)))
    throw ConfigError("lidar simulator: index_bucket_deg must be within 0.01..90");
  if (static_cast<std::size_t>(config_.ground_surface) >= kSurfaceCount)
    throw ConfigError("lidar simulator: unknown ground surface");
  if (config_.max_packets_per_call == 0) throw ConfigError("lidar simulator: max_packets_per_call must be positive");
  for (std::size_t s = 0; s < kSurfaceCount; ++s) {
    const SurfaceResponse& r = config_.surfaces[s];
    if (!(in(r.reflectivity, 1e-6, 1.0) && in(r.intensity_at_normal, 1.0, 255.0))) {
      throw ConfigError("lidar simulator: surface " + std::to_string(s) +
                        " needs reflectivity in (0, 1] and intensity_at_normal in 1..255");
    }
  }
  calibration_.finalize();
  lasers_.resize(kLasers);
  for (std::size_t i = 0; i < kLasers; ++i) {
    const lidar::LaserCorrection& c = calibration_.lasers[i];
    if (c.laser_id != static_cast<int>(i)) throw ConfigError("lidar simulator: calibration laser ids must be 0..31");
    if (c.two_pt_correction_available)
      throw ConfigError("lidar simulator: two-point distance correction is not simulated");
    if (!(std::isfinite(c.vert_correction_rad) && std::isfinite(c.rot_correction_rad) &&
          std::isfinite(c.vert_offset_m) && std::isfinite(c.horiz_offset_m) && std::isfinite(c.dist_correction_m))) {
      throw ConfigError("lidar simulator: calibration of laser " + std::to_string(i) + " is not finite");
    }
    lasers_[i] = {std::cos(c.vert_correction_rad),
                  std::sin(c.vert_correction_rad),
                  std::cos(c.rot_correction_rad),
                  std::sin(c.rot_correction_rad),
                  c.vert_offset_m,
                  c.horiz_offset_m,
                  c.dist_correction_m};
  }
  deg_per_ns_ = config_.rpm * 6.0 * 1e-9;  // rpm / 60 * 360 deg per s
  step_deg_ = deg_per_ns_ * static_cast<double>(kFiringPeriodNs);
}

TimestampNs LidarSimulator::next_packet_ns() const noexcept {
  return anchor_ns_ + static_cast<std::int64_t>(next_packet_) * kPacketPeriodNs;
}

double LidarSimulator::uniform01() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

double LidarSimulator::standard_normal() {
  // Box-Muller; the second value of each pair is kept for the next call.
  if (have_spare_normal_) {
    have_spare_normal_ = false;
    return spare_normal_;
  }
  const double u1 = 1.0 - uniform01();  // (0, 1]
  const double u2 = uniform01();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_normal_ = r * std::sin(kTwoPi * u2);
  have_spare_normal_ = true;
  return r * std::cos(kTwoPi * u2);
}

void LidarSimulator::build_index(const SceneSnapshot& scene, const RigidMotion& motion, TimestampNs first_ns,
                                 TimestampNs last_ns, ObjectId self_id, Index& index, LidarSimStats& stats) const {
  index.ref_ns = first_ns + (last_ns - first_ns) / 2;
  const double half_span_s = to_seconds(std::max(index.ref_ns - first_ns, last_ns - index.ref_ns));
  const Eigen::Vector3d sensor = motion.pose_at(index.ref_ns).translation();
  double emitter_offset_m = 0.0;
  for (const Laser& l : lasers_)
    emitter_offset_m = std::max(emitter_offset_m, std::fabs(l.vert_offset_m) + std::fabs(l.horiz_offset_m));
  // Any beam origin during the call lies within this xy distance of `sensor`.
  const double sensor_margin_m = motion.velocity_mps.head<2>().norm() * half_span_s + emitter_offset_m + 1e-3;

  index.bucket_rad = config_.index_bucket_deg * kDegToRad;
  index.n_buckets = static_cast<std::size_t>(std::ceil(kTwoPi / index.bucket_rad));
  index.have_ground = ground_valid(scene.ground);
  const double dt_ref_s = to_seconds(index.ref_ns - scene.time_ns);

  struct Span {
    std::uint32_t slot;
    std::int64_t lo, hi;  // bucket numbers before wrapping, inclusive
  };
  std::vector<Span> spans;
  spans.reserve(scene.boxes.size());
  for (const SceneBox& b : scene.boxes) {
    if (self_id != 0 && b.id == self_id) continue;
    if (!box_valid(b)) {
      ++stats.invalid_boxes;
      continue;
    }
    IndexedBox ib{};
    ib.cx = b.centre_m.x() + b.velocity_mps.x() * dt_ref_s;
    ib.cy = b.centre_m.y() + b.velocity_mps.y() * dt_ref_s;
    ib.cz = b.centre_m.z() + b.velocity_mps.z() * dt_ref_s;
    ib.vx = b.velocity_mps.x();
    ib.vy = b.velocity_mps.y();
    ib.vz = b.velocity_mps.z();
    ib.yaw_ref = b.yaw_rad + b.yaw_rate_radps * dt_ref_s;
    ib.cos_yaw = std::cos(ib.yaw_ref);
    ib.sin_yaw = std::sin(ib.yaw_ref);
    ib.yaw_rate = b.yaw_rate_radps;
    ib.hl = 0.5 * b.length_m;
    ib.hw = 0.5 * b.width_m;
    ib.hh = 0.5 * b.height_m;
    ib.radius_sq = ib.hl * ib.hl + ib.hw * ib.hw + ib.hh * ib.hh;
    ib.surface = b.surface;
    // Footprint circle widened by the box's and the sensor's motion.
    const double radius_m = std::hypot(ib.hl, ib.hw) + b.velocity_mps.head<2>().norm() * half_span_s + sensor_margin_m;
    const double dx = ib.cx - sensor.x();
    const double dy = ib.cy - sensor.y();
    const double d = std::hypot(dx, dy);
    ib.near_m = std::max(0.0, d - radius_m);
    if (ib.near_m >= config_.max_range_m) continue;
    const auto slot = static_cast<std::uint32_t>(index.boxes.size());
    index.boxes.push_back(ib);
    index.ids.push_back(b.id);
    if (d <= radius_m * 1.0001 + 0.5) {
      index.always.push_back(slot);
      continue;
    }
    const double centre = std::atan2(dy, dx);
    const double half = std::asin(std::min(1.0, radius_m / d));
    const auto lo = static_cast<std::int64_t>(std::floor((centre - half) / index.bucket_rad));
    const auto hi = static_cast<std::int64_t>(std::floor((centre + half) / index.bucket_rad));
    if (hi - lo + 1 >= static_cast<std::int64_t>(index.n_buckets)) {
      index.always.push_back(slot);
      continue;
    }
    spans.push_back({slot, lo, hi});
  }
  const auto n = static_cast<std::int64_t>(index.n_buckets);
  auto wrap = [n](std::int64_t k) { return static_cast<std::size_t>(((k % n) + n) % n); };
  index.offsets.assign(index.n_buckets + 1, 0);
  for (const Span& s : spans) {
    for (std::int64_t k = s.lo; k <= s.hi; ++k) ++index.offsets[wrap(k) + 1];
  }
  for (std::size_t k = 0; k < index.n_buckets; ++k) index.offsets[k + 1] += index.offsets[k];
  index.entries.resize(index.offsets.back());
  std::vector<std::uint32_t> fill(index.offsets.begin(), index.offsets.end() - 1);
  for (const Span& s : spans) {
    for (std::int64_t k = s.lo; k <= s.hi; ++k) index.entries[fill[wrap(k)]++] = s.slot;
  }
  for (std::size_t k = 0; k < index.n_buckets; ++k) {
    std::sort(index.entries.begin() + index.offsets[k], index.entries.begin() + index.offsets[k + 1],
              [&index](std::uint32_t a, std::uint32_t b) {
                return index.boxes[a].near_m < index.boxes[b].near_m ||
                       (index.boxes[a].near_m == index.boxes[b].near_m && a < b);
              });
  }
}

namespace {

/// Distance along the unit ray (o, u) to the box at `dt_s` from the index
/// time, and the cosine of the incidence angle; false when missed or when
/// the origin is inside the box.
template <typename Box>
bool intersect_box(const Box& b, double dt_s, const Eigen::Vector3d& o, const Eigen::Vector3d& u, double t_best,
                   double& t_out, double& cos_out) {
  const double px = o.x() - (b.cx + b.vx * dt_s);
  const double py = o.y() - (b.cy + b.vy * dt_s);
  const double pz = o.z() - (b.cz + b.vz * dt_s);
  // Bounding sphere first: most candidates of a bucket are missed.
  const double along = -(px * u.x() + py * u.y() + pz * u.z());
  const double dist_sq = px * px + py * py + pz * pz;
  if (dist_sq - along * along > b.radius_sq) return false;
  if (along < 0.0 && dist_sq > b.radius_sq) return false;                                 // behind the origin
  if (along > t_best && (along - t_best) * (along - t_best) > b.radius_sq) return false;  // beyond the best hit
  double c = b.cos_yaw, s = b.sin_yaw;
  if (b.yaw_rate != 0.0) {
    const double dyaw = b.yaw_rate * dt_s;
    if (std::fabs(dyaw) < 0.05) {
      // cos / sin of yaw_ref + dyaw by the angle sum with short series (error < 1e-13).
      const double d2 = dyaw * dyaw;
      const double cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 / 720.0));
      const double sd = dyaw * (1.0 - d2 * (1.0 / 6.0 - d2 / 120.0));
      const double c0 = c;
      c = c0 * cd - s * sd;
      s = s * cd + c0 * sd;
    } else {
      c = std::cos(b.yaw_ref + dyaw);
      s = std::sin(b.yaw_ref + dyaw);
    }
  }
  const double l[3] = {c * px + s * py, -s * px + c * py, pz};
  const double d[3] = {c * u.x() + s * u.y(), -s * u.x() + c * u.y(), u.z()};
  const double h[3] = {b.hl, b.hw, b.hh};
  double t_near = -1e300, t_far = 1e300;
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (std::fabs(l[i]) > h[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double t1 = (-h[i] - l[i]) * inv;
    double t2 = (h[i] - l[i]) * inv;
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) {
      t_near = t1;
      axis = i;
    }
    t_far = std::min(t_far, t2);
    if (t_near > t_far) return false;
  }
  if (!(t_near > 0.0)) return false;
  t_out = t_near;
  cos_out = std::fabs(d[axis]);
  return true;
}

}  // namespace

void LidarSimulator::encode_packet(const SceneSnapshot& scene, const RigidMotion& motion, const Index& index,
                                   std::uint64_t packet_number, std::int64_t clock_offset_ns, SimulatedPacket& packet,
                                   std::vector<std::uint32_t>& hits, LidarSimStats& stats) {
  const bool pose_ok = motion_valid(motion);
  const GroundPlane& g = scene.ground;
  const Eigen::Vector3d ground_normal = Eigen::Vector3d(-g.gradient.x(), -g.gradient.y(), 1.0).normalized();
  const double resolution = calibration_.distance_resolution_m;
  const std::uint64_t first_firing = packet_number * kFiringsPerPacket;
  const TimestampNs packet_ns = anchor_ns_ + static_cast<std::int64_t>(packet_number) * kPacketPeriodNs;
  packet.true_stamp_ns = packet_ns;
  packet.sensor_stamp_ns = packet_ns + clock_offset_ns;
  packet.true_send_ns = packet_ns + kPacketPeriodNs;
  std::uint8_t* raw = packet.bytes.data();

  for (std::size_t b = 0; b < kFiringsPerPacket; ++b) {
    const std::uint64_t firing = first_firing + b;
    const TimestampNs block_ns = packet_ns + static_cast<std::int64_t>(b) * kFiringPeriodNs;
    const double block_azimuth_deg =
        std::fmod(config_.initial_azimuth_deg + static_cast<double>(firing) * step_deg_, 360.0);
    std::uint8_t* block = raw + b * kBlockBytes;
    block[0] = 0xFF;
    block[1] = 0xEE;
    put_u16(block + 2, static_cast<std::uint32_t>(std::lround(block_azimuth_deg * 100.0)) % 36000U);
    ++stats.firings;
    if (!pose_ok) ++stats.invalid_poses;
    for (std::size_t pair = 0; pair < kLasers / 2; ++pair) {
      const DurationNs pair_offset_ns = static_cast<DurationNs>(pair) * kPairOffsetNs;
      const TimestampNs fire_ns = block_ns + pair_offset_ns;
      const double encoder_rad = (block_azimuth_deg + static_cast<double>(pair_offset_ns) * deg_per_ns_) * kDegToRad;
      const double cos_encoder = std::cos(encoder_rad), sin_encoder = std::sin(encoder_rad);
      Eigen::Isometry3d T_map_lidar = Eigen::Isometry3d::Identity();
      if (pose_ok) T_map_lidar = motion.pose_at(fire_ns);
      const double dt_s = to_seconds(fire_ns - index.ref_ns);
      for (std::size_t j = 2 * pair; j < 2 * pair + 2; ++j) {
        ++stats.rays;
        std::uint8_t* channel = block + 4 + 3 * j;
        channel[0] = channel[1] = channel[2] = 0;
        if (!pose_ok) {
          ++stats.no_surface;
          continue;
        }
        const Laser& laser = lasers_[j];
        // Beam azimuth = encoder azimuth - rot_correction (angle difference identities).
        const double ca = cos_encoder * laser.cos_rot + sin_encoder * laser.sin_rot;
        const double sa = sin_encoder * laser.cos_rot - cos_encoder * laser.sin_rot;
        // Beam in the lidar frame, the inverse of the decoder's point equation.
        const Eigen::Vector3d dir_lidar(laser.cos_vert * ca, -laser.cos_vert * sa, laser.sin_vert);
        const Eigen::Vector3d origin_lidar(-laser.vert_offset_m * laser.sin_vert * ca + laser.horiz_offset_m * sa,
                                           laser.vert_offset_m * laser.sin_vert * sa + laser.horiz_offset_m * ca,
                                           laser.vert_offset_m * laser.cos_vert);
        const Eigen::Vector3d o = T_map_lidar * origin_lidar;
        const Eigen::Vector3d u = T_map_lidar.linear() * dir_lidar;

        Hit hit;
        hit.slot = -2;
        hit.t_m = config_.max_range_m;
        if (index.have_ground) {
          const double above_m = o.z() - g.z_at(o.x(), o.y());
          const double closing = g.gradient.x() * u.x() + g.gradient.y() * u.y() - u.z();  // > 0: approaching the plane
          if (above_m > 0.0 && closing > 0.0) {
            const double t = above_m / closing;
            if (t < hit.t_m) {
              hit.t_m = t;
              hit.slot = -1;
              hit.cos_incidence = std::fabs(u.dot(ground_normal));
              hit.surface = config_.ground_surface;
            }
          }
        }
        auto test = [&](std::uint32_t slot) {
          ++stats.box_tests;
          double t = 0, cos_i = 1;
          if (intersect_box(index.boxes[slot], dt_s, o, u, hit.t_m, t, cos_i) && t < hit.t_m) {
            hit.t_m = t;
            hit.cos_incidence = cos_i;
            hit.slot = slot;
            hit.surface = index.boxes[slot].surface;
          }
        };
        for (const std::uint32_t slot : index.always) test(slot);
        if (u.x() * u.x() + u.y() * u.y() > 1e-18) {
          const double theta = std::atan2(u.y(), u.x());
          const auto k = static_cast<std::int64_t>(std::floor(theta / index.bucket_rad));
          const auto n = static_cast<std::int64_t>(index.n_buckets);
          const auto bucket = static_cast<std::size_t>(((k % n) + n) % n);
          for (std::uint32_t e = index.offsets[bucket]; e < index.offsets[bucket + 1]; ++e) {
            const std::uint32_t slot = index.entries[e];
            if (index.boxes[slot].near_m > hit.t_m) break;  // sorted: nothing nearer follows
            test(slot);
          }
        } else {
          for (std::uint32_t slot = 0; slot < index.boxes.size(); ++slot) test(slot);
        }

        if (hit.slot == -2) {
          ++stats.no_surface;
          continue;
        }
        if (hit.t_m < config_.min_range_m) {
          ++stats.too_close;
          continue;
        }
        const SurfaceResponse& response = config_.surfaces[static_cast<std::size_t>(hit.surface)];
        const double cos_i = std::clamp(hit.cos_incidence, 0.0, 1.0);
        const double r50 =
            config_.max_range_m * std::sqrt(response.reflectivity * cos_i / config_.reference_reflectivity);
        const double p_return =
            r50 > 1e-6 ? 1.0 / (1.0 + std::exp((hit.t_m - r50) / (config_.fade_width_fraction * r50))) : 0.0;
        if (uniform01() >= p_return) {
          ++stats.faded;
          continue;
        }
        if (config_.drop_probability > 0.0 && uniform01() < config_.drop_probability) {
          ++stats.dropped;
          continue;
        }
        const double measured_m = hit.t_m + config_.range_noise_sigma_m * standard_normal();
        const double units = std::round((measured_m - laser.dist_correction_m) / resolution);
        if (!(units >= 1.0)) {
          ++stats.too_close;
          continue;
        }
        if (units > 65535.0) {
          ++stats.no_surface;
          continue;
        }
        const double attenuation = std::exp(-hit.t_m / config_.intensity_range_decay_m);
        double intensity = 0.0;
        if (response.retro_reflective) {
          intensity = 101.0 + (response.intensity_at_normal - 101.0) * std::pow(cos_i, 0.2) * attenuation;
        } else {
          intensity = response.intensity_at_normal * (1.0 - config_.incidence_weight * (1.0 - cos_i)) * attenuation;
        }
        put_u16(channel, static_cast<std::uint32_t>(units));
        channel[2] = static_cast<std::uint8_t>(std::clamp(std::lround(intensity), 1L, 255L));
        ++stats.returns;
        if (hit.slot == -1) {
          ++stats.ground_returns;
        } else {
          ++stats.object_returns;
          ++hits[static_cast<std::size_t>(hit.slot)];
        }
      }
    }
  }
  const std::int64_t sensor_in_hour_ns =
      packet.sensor_stamp_ns - floor_div(packet.sensor_stamp_ns, kNsPerHour) * kNsPerHour;
  put_u32(raw + 1200, static_cast<std::uint32_t>(sensor_in_hour_ns / 1000));
  raw[1204] = kModeStrongest;
  raw[1205] = lidar::product_id(lidar::VelodyneModel::kVlp32c);
  ++stats.packets;
}

RotationOutput LidarSimulator::simulate(const SceneSnapshot& scene, const RigidMotion& T_map_lidar_motion,
                                        TimestampNs begin_ns, TimestampNs end_ns, std::int64_t clock_offset_ns,
                                        ObjectId self_id) {
  RotationOutput out;
  if (end_ns <= begin_ns) return out;
  if (!started_) {
    started_ = true;
    anchor_ns_ = begin_ns;
    next_packet_ = 0;
  }
  // Packets p with anchor + p * period in [begin, end).
  const std::int64_t first_wanted = std::max<std::int64_t>(0, ceil_div(begin_ns - anchor_ns_, kPacketPeriodNs));
  const std::int64_t end_wanted = std::max<std::int64_t>(0, ceil_div(end_ns - anchor_ns_, kPacketPeriodNs));
  if (static_cast<std::int64_t>(next_packet_) < first_wanted) {
    out.stats.skipped_packets += static_cast<std::uint64_t>(first_wanted) - next_packet_;
    next_packet_ = static_cast<std::uint64_t>(first_wanted);
  }
  if (static_cast<std::int64_t>(next_packet_) >= end_wanted) {
    stats_.skipped_packets += out.stats.skipped_packets;
    return out;
  }
  std::uint64_t count = static_cast<std::uint64_t>(end_wanted) - next_packet_;
  std::uint64_t skipped_after = 0;
  if (count > config_.max_packets_per_call) {
    skipped_after = count - config_.max_packets_per_call;
    count = config_.max_packets_per_call;
  }

  const TimestampNs first_ns = next_packet_ns();
  const TimestampNs last_ns = first_ns + static_cast<std::int64_t>(count) * kPacketPeriodNs;
  Index index;
  build_index(scene, T_map_lidar_motion, first_ns, last_ns, self_id, index, out.stats);
  std::vector<std::uint32_t> hits(index.boxes.size(), 0U);
  out.packets.resize(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    encode_packet(scene, T_map_lidar_motion, index, next_packet_ + i, clock_offset_ns, out.packets[i], hits, out.stats);
  }
  next_packet_ += count + skipped_after;
  out.stats.skipped_packets += skipped_after;

  for (std::size_t slot = 0; slot < hits.size(); ++slot) {
    if (hits[slot] > 0) out.hits_per_object.emplace_back(index.ids[slot], hits[slot]);
  }
  std::sort(out.hits_per_object.begin(), out.hits_per_object.end());
  // The same id on several boxes (e.g. a truck's cab and trailer) adds up.
  std::size_t w = 0;
  for (std::size_t r = 0; r < out.hits_per_object.size(); ++r) {
    if (w > 0 && out.hits_per_object[w - 1].first == out.hits_per_object[r].first) {
      out.hits_per_object[w - 1].second += out.hits_per_object[r].second;
    } else {
      out.hits_per_object[w++] = out.hits_per_object[r];
    }
  }
  out.hits_per_object.resize(w);
  out.ground_returns = static_cast<std::uint32_t>(out.stats.ground_returns);

  auto add = [](LidarSimStats& a, const LidarSimStats& b) {
    a.packets += b.packets;
    a.firings += b.firings;
    a.rays += b.rays;
    a.returns += b.returns;
    a.ground_returns += b.ground_returns;
    a.object_returns += b.object_returns;
    a.no_surface += b.no_surface;
    a.too_close += b.too_close;
    a.faded += b.faded;
    a.dropped += b.dropped;
    a.box_tests += b.box_tests;
    a.skipped_packets += b.skipped_packets;
    a.invalid_boxes += b.invalid_boxes;
    a.invalid_poses += b.invalid_poses;
  };
  add(stats_, out.stats);
  return out;
}

}  // namespace cooptraj::sim
