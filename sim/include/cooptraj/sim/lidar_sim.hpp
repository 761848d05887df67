#pragma once
/// @file lidar_sim.hpp
/// Simulated Velodyne VLP-32C: casts every laser firing into a SceneSnapshot
/// and encodes the returns as real 1206-byte VLP-32C data packets, which the
/// project's own VelodyneDecoder decodes.
///
/// Sensor model (Velodyne VLP-32C user manual 63-9325; the same timing table
/// edge_agent/lib/lidar/src/velodyne_decoder.cpp decodes with):
///  - one firing sequence (a packet's data block) every 55.296 us; the 32
///    lasers fire in pairs, channels 2k and 2k+1 at k * 2.304 us into it;
///    12 sequences per packet, so a packet spans 663.552 us;
///  - the head turns at `rpm` (600 rpm: 0.199 deg per sequence, ~1808
///    sequences per rotation); azimuth is clockwise from +x seen from above;
///  - channel j's beam leaves at the encoder azimuth at its firing time minus
///    the calibration's rot_correction, at elevation vert_correction, from the
///    emitter offsets (vert_offset / horiz_offset) the decoder applies; the
///    decoder's distance is the length along that beam (minus dist_correction);
///  - rolling shutter: each firing pair uses the sensor pose at its own firing
///    time (RigidMotion::pose_at) and every box at that time (extrapolated
///    from the snapshot with its velocity and yaw rate);
///  - the first surface along the ray wins (boxes and the ground plane); that
///    surface returns or not (fading, random drop) — nothing behind it is seen.
///
/// Return probability: a Lambertian link budget. The received signal of a
/// surface of reflectivity rho at incidence angle theta and range r goes as
/// rho cos(theta) / r^2, so the range at which a return is detected half of
/// the time is
///   r50 = max_range_m * sqrt(rho cos(theta) / reference_reflectivity),
/// and p(return) = 1 / (1 + exp((r - r50) / (fade_width_fraction * r50))),
/// with a hard cut at max_range_m; then independent random drop.
///
/// Intensity (the packet's calibrated reflectivity byte, Velodyne convention
/// 0..100 diffuse, 101..255 retro-reflective):
///   diffuse: intensity_at_normal * (1 - incidence_weight (1 - cos theta)) * exp(-r / intensity_range_decay_m)
///   retro:   101 + (intensity_at_normal - 101) * cos(theta)^0.2 * exp(-r / intensity_range_decay_m)
/// rounded and clamped to [1, 255].
///
/// Default surface table (default_surface_table()):
///   surface     reflectivity  intensity_at_normal  retro
///   asphalt     0.12          12                   no
///   gravel      0.25          25                   no
///   paint       0.50          50                   no
///   plate       0.90          230                  yes
///   vegetation  0.35          35                   no
///   concrete    0.40          40                   no
///   metal       0.60          60                   no
///
/// Speed: at the start of each call the boxes are bucketed by the map
/// azimuth interval their footprint circle subtends from the sensor (the
/// circle widened by box and sensor motion over the call), each bucket sorted
/// by distance; a ray tests only its bucket and stops at the first box that
/// starts beyond its best hit.
///
/// Pure: no files, sockets or clocks. Deterministic: the same seed and the
/// same calls give identical bytes (std::mt19937_64 with the project's own
/// uniform / normal transforms).

#include <array>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "cooptraj/common/time.hpp"
#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/sim/scene.hpp"

namespace cooptraj::sim {

/// LiDAR response of one surface material.
struct SurfaceResponse {
  double reflectivity = 0.5;          ///< Lambertian reflectivity for the detection budget, (0, 1]
  double intensity_at_normal = 50.0;  ///< reflectivity byte at normal incidence and zero range, 1..255
  bool retro_reflective = false;      ///< byte range 101..255, weak incidence dependence
};

/// Number of Surface values (the table's size).
inline constexpr std::size_t kSurfaceCount = 7;

/// The documented default table (see the file comment), indexed by Surface.
std::array<SurfaceResponse, kSurfaceCount> default_surface_table();

/// Simulator settings.
struct LidarSimConfig {
  lidar::VelodyneModel model = lidar::VelodyneModel::kVlp32c;  ///< only kVlp32c is simulated
  double rpm = 600.0;                                          ///< rotation rate [rev/min], 300..1200
  double initial_azimuth_deg = 0.0;                            ///< encoder azimuth of the very first firing [deg]
  double min_range_m = 1.0;                                    ///< closer surfaces give no return [m]
  double max_range_m = 200.0;                                  ///< no return at or beyond [m]
  double reference_reflectivity = 0.10;  ///< reflectivity detected half the time at max_range_m at normal incidence
  double fade_width_fraction = 0.10;     ///< width of the fade-out band relative to r50
  double range_noise_sigma_m = 0.03;     ///< Gaussian range noise, 1 sigma [m]
  double drop_probability = 0.0;         ///< independent random loss of a return, [0, 1)
  double incidence_weight = 0.6;         ///< how much of a diffuse intensity falls off with 1 - cos(incidence), [0, 1]
  double intensity_range_decay_m = 400.0;  ///< range scale of the intensity fall-off [m]
  std::array<SurfaceResponse, kSurfaceCount> surfaces = default_surface_table();  ///< by Surface
  Surface ground_surface = Surface::kAsphalt;                                     ///< what the ground plane is made of
  double index_bucket_deg = 0.5;            ///< azimuth bucket width of the box index [deg]
  std::size_t max_packets_per_call = 4000;  ///< one call emits at most this many packets (~2.6 s); the rest is skipped
};

/// One simulated UDP payload.
struct SimulatedPacket {
  std::array<std::uint8_t, 1206> bytes{};  ///< the VLP-32C data packet
  TimestampNs sensor_stamp_ns = 0;  ///< first firing of the packet on the sensor clock (true + clock offset) [ns]
  TimestampNs true_stamp_ns = 0;    ///< first firing of the packet in true time [ns]
  /// True time the sensor has finished the packet's last firing and sends it:
  /// true_stamp_ns + 12 x 55.296 us [ns].
  TimestampNs true_send_ns = 0;
};

/// What happened to the firings (cumulative in the simulator, per call in RotationOutput).
struct LidarSimStats {
  std::uint64_t packets = 0;          ///< packets emitted
  std::uint64_t firings = 0;          ///< firing sequences (data blocks) emitted
  std::uint64_t rays = 0;             ///< laser shots (32 per firing)
  std::uint64_t returns = 0;          ///< shots with a non-zero distance
  std::uint64_t ground_returns = 0;   ///< returns from the ground plane
  std::uint64_t object_returns = 0;   ///< returns from boxes
  std::uint64_t no_surface = 0;       ///< nothing within max range
  std::uint64_t too_close = 0;        ///< first surface nearer than min_range_m
  std::uint64_t faded = 0;            ///< first surface too weak to detect
  std::uint64_t dropped = 0;          ///< random drop
  std::uint64_t box_tests = 0;        ///< ray-box tests done (index efficiency)
  std::uint64_t skipped_packets = 0;  ///< packet slots skipped: a gap between calls or max_packets_per_call
  std::uint64_t invalid_boxes = 0;    ///< boxes ignored for non-finite or non-positive values
  std::uint64_t invalid_poses = 0;    ///< firings without a finite sensor pose (no returns)
};

/// The result of one call.
struct RotationOutput {
  std::vector<SimulatedPacket> packets;  ///< in firing order, continuing the previous call's stream
  /// Returns per object id, sorted by id; only objects with at least one return.
  std::vector<std::pair<ObjectId, std::uint32_t>> hits_per_object;
  std::uint32_t ground_returns = 0;  ///< returns from the ground plane
  LidarSimStats stats;               ///< this call only

  /// Returns object `id` got (0 when none).
  [[nodiscard]] std::uint32_t returns_of(ObjectId id) const noexcept;
};

/// Simulates one VLP-32C as a continuous packet stream.
class LidarSimulator {
 public:
  /// Throws cooptraj::ConfigError on a model other than VLP-32C, a calibration
  /// that is not 32 lasers or uses two-point correction, or an invalid setting
  /// (rpm outside 300..1200, ranges, probabilities, surface table).
  LidarSimulator(const LidarSimConfig& config, lidar::Calibration calibration, std::uint64_t seed);

  /// Emits every packet whose first firing lies in [begin_ns, end_ns) (true
  /// time [ns]) and was not emitted before. The firing grid starts at the
  /// first call's begin_ns with initial_azimuth_deg and then runs on without
  /// gaps or overlaps: calls for [t0, t1), [t1, t2), ... give one continuous
  /// stream; a call starting after the next firing skips (counts) the packets
  /// in between, keeping the azimuth phase.
  ///
  /// `scene`: the boxes and the ground (map frame); boxes move with their
  /// velocity and yaw rate from scene.time_ns. `T_map_lidar_motion`: the
  /// lidar frame (x forward at azimuth 0, y left, z up) in the map frame.
  /// `clock_offset_ns`: sensor clock minus true time, used for the packet
  /// timestamps. `self_id`: box never hit (the carrying vehicle; 0 = none).
  /// Bad input (empty interval, non-finite values) never throws: it gives
  /// fewer packets or returns and is counted in the stats.
  RotationOutput simulate(const SceneSnapshot& scene, const RigidMotion& T_map_lidar_motion, TimestampNs begin_ns,
                          TimestampNs end_ns, std::int64_t clock_offset_ns, ObjectId self_id);

  /// True time of the first firing of the next packet (the first call's
  /// begin_ns before any call).
  [[nodiscard]] TimestampNs next_packet_ns() const noexcept;
  /// Encoder azimuth step between successive firings [deg].
  [[nodiscard]] double azimuth_step_deg() const noexcept { return step_deg_; }
  [[nodiscard]] const LidarSimConfig& config() const noexcept { return config_; }
  [[nodiscard]] const lidar::Calibration& calibration() const noexcept { return calibration_; }
  /// Cumulative counters over all calls.
  [[nodiscard]] const LidarSimStats& stats() const noexcept { return stats_; }

  /// Firing sequence period (one data block) [ns].
  static constexpr DurationNs kFiringPeriodNs = 55'296;
  /// Offset between successive laser pairs within a firing [ns].
  static constexpr DurationNs kPairOffsetNs = 2'304;
  /// Firing sequences per packet.
  static constexpr std::size_t kFiringsPerPacket = 12;
  /// Span of one packet [ns].
  static constexpr DurationNs kPacketPeriodNs = kFiringPeriodNs * static_cast<DurationNs>(kFiringsPerPacket);

 private:
  struct Laser {
    double cos_vert, sin_vert;
    double cos_rot, sin_rot;  ///< of rot_correction
    double vert_offset_m, horiz_offset_m;
    double dist_correction_m;
  };
  struct IndexedBox;
  struct Index;
  struct Hit;

  void build_index(const SceneSnapshot& scene, const RigidMotion& motion, TimestampNs first_ns, TimestampNs last_ns,
                   ObjectId self_id, Index& index, LidarSimStats& stats) const;
  void encode_packet(const SceneSnapshot& scene, const RigidMotion& motion, const Index& index,
                     std::uint64_t packet_number, std::int64_t clock_offset_ns, SimulatedPacket& packet,
                     std::vector<std::uint32_t>& hits, LidarSimStats& stats);
  double uniform01();
  double standard_normal();

  LidarSimConfig config_;
  lidar::Calibration calibration_;
  std::vector<Laser> lasers_;
  std::mt19937_64 rng_;
  bool have_spare_normal_ = false;
  double spare_normal_ = 0.0;
  double step_deg_ = 0.0;    ///< encoder azimuth per firing [deg]
  double deg_per_ns_ = 0.0;  ///< encoder azimuth rate [deg/ns]
  bool started_ = false;
  TimestampNs anchor_ns_ = 0;      ///< first firing of packet 0
  std::uint64_t next_packet_ = 0;  ///< number of the next packet to emit
  LidarSimStats stats_;
};

}  // namespace cooptraj::sim
