#pragma once
/// @file velodyne_decoder.hpp
/// Velodyne VLP-16 / VLP-32C / HDL-32E data packet decoding.
///
/// Packet layout (Velodyne user manuals): 1206-byte UDP payload = 12 data
/// blocks of 100 bytes (flag 0xFFEE, azimuth uint16 LE in 0.01 deg, 32 x
/// {distance uint16 LE, reflectivity uint8}), a 4-byte timestamp (us past the
/// top of the hour) and 2 factory bytes (return mode 0x37 strongest / 0x38
/// last / 0x39 dual; product id 0x21 HDL-32E, 0x22 VLP-16, 0x28 VLP-32C).
/// 512-byte position packets are recognised and counted, not decoded.
///
/// Everything per laser and per firing slot is precomputed in the constructor
/// (sin/cos of elevation, sin/cos of azimuth at 0.01 deg resolution, per-point
/// time offsets and azimuth interpolation fractions), so decoding does no
/// trigonometry.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar {

inline constexpr std::size_t kVelodynePacketBytes = 1206;
inline constexpr std::size_t kVelodynePositionPacketBytes = 512;
inline constexpr std::size_t kVelodyneBlocksPerPacket = 12;
inline constexpr std::size_t kVelodyneChannelsPerBlock = 32;

/// Which echoes to keep.
enum class ReturnSelection : std::uint8_t {
  kStrongest,  ///< single return; from a dual packet the brighter echo of each pair
  kLast,       ///< single return; from a dual packet the last echo
  kDual,       ///< both echoes of a dual packet (a repeated identical echo is dropped)
};

/// How the azimuth of each firing is interpolated between block azimuths.
enum class AzimuthInterpolation : std::uint8_t {
  /// Azimuth at the firing time of each laser (manuals' timing tables; VLP-32C
  /// fires its lasers in pairs). The last block of a packet extrapolates with
  /// the previous block spacing.
  kFiringTime,
  /// Reproduces tier4/nebula's VLP-32C decoder: VLP-32C channel j is offset
  /// by j (not j/2) firing slots, and the last block of a single-return packet
  /// is not interpolated. Other models behave as kFiringTime.
  kNebulaCompatible,
};

/// Where per-point times come from.
enum class PacketTimeSource : std::uint8_t {
  /// Packet's us-past-the-hour, the hour taken from the receipt time (the one
  /// within 30 min). Right for a sensor synchronised by GNSS PPS / PTP; an
  /// unsynchronised sensor's clock is off by an arbitrary amount.
  kSensorTopOfHour,
  kReceipt,  ///< receipt / capture time of the packet (always safe; includes network jitter)
};

/// Decoder settings.
struct DecoderConfig {
  VelodyneModel model = VelodyneModel::kVlp32c;
  ReturnSelection return_selection = ReturnSelection::kStrongest;
  AzimuthInterpolation azimuth_interpolation = AzimuthInterpolation::kFiringTime;
  PacketTimeSource time_source = PacketTimeSource::kReceipt;
  double min_range_m = 0.4;          ///< points at or below are dropped [m]
  double max_range_m = 200.0;        ///< points at or above are dropped [m]
  /// Kept sector of firing (block) azimuths, inclusive [deg]; min > max wraps
  /// through 0 (e.g. 270 -> 90 keeps the front half). 0 -> 360 keeps all.
  double cloud_min_angle_deg = 0.0;
  double cloud_max_angle_deg = 360.0;
};

/// What the decoder saw (cumulative).
struct DecoderStats {
  std::uint64_t packets = 0;               ///< payloads offered
  std::uint64_t data_packets = 0;          ///< decoded data packets
  std::uint64_t position_packets = 0;      ///< 512-byte position packets (not decoded)
  std::uint64_t rejected_packets = 0;      ///< wrong size or no valid block
  std::uint64_t invalid_blocks = 0;        ///< bad flag or azimuth >= 360 deg
  std::uint64_t product_id_mismatch = 0;   ///< product byte is known but not the configured model
  std::uint64_t return_mode_mismatch = 0;  ///< single-return packet of the other kind than requested
  std::uint64_t unknown_return_mode = 0;   ///< factory byte not 0x37/0x38/0x39 (decoded as strongest)
  std::uint64_t bad_timestamp = 0;         ///< us-past-hour >= 3600 s (receipt time used)
  std::uint64_t points = 0;                ///< points emitted
  std::uint64_t no_return = 0;             ///< zero distance
  std::uint64_t out_of_range = 0;          ///< outside (min_range, max_range)
  std::uint64_t outside_sector = 0;        ///< firing azimuth outside the cloud angles
  std::uint64_t dual_duplicates = 0;       ///< dual echo identical to its partner, dropped
};

/// Decodes Velodyne data packets into points.
class VelodyneDecoder {
 public:
  /// Throws cooptraj::ConfigError on a calibration whose laser count does not
  /// match the model or an invalid range / angle setting.
  VelodyneDecoder(const DecoderConfig& config, Calibration calibration);

  /// Decodes one UDP payload received at `receipt_ns` and appends its points
  /// (firing order) to `out`. Position packets return ok with no points.
  /// Errors (nothing appended): kTruncated / kInvalidArgument for a payload of
  /// the wrong size, kInvalidArgument when no block is valid.
  Status decode(std::span<const std::uint8_t> payload, TimestampNs receipt_ns, std::vector<LidarPoint>& out);

  /// Time of the first firing of a data packet (see PacketTimeSource).
  [[nodiscard]] TimestampNs packet_time(std::span<const std::uint8_t> payload, TimestampNs receipt_ns);

  [[nodiscard]] const DecoderStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const DecoderConfig& config() const noexcept { return config_; }
  [[nodiscard]] const Calibration& calibration() const noexcept { return calibration_; }

 private:
  struct LaserTable {
    float cos_vert;
    float sin_vert;
    float vert_offset_m;
    float horiz_offset_m;
    float dist_correction_m;
    float dist_correction_x_m;
    float dist_correction_y_m;
    float rot_correction_cdeg;
    float focal_offset;
    float focal_slope;
    float min_intensity;
    float max_intensity;
    bool two_point;
    std::uint16_t ring;
  };
  DecoderConfig config_;
  Calibration calibration_;
  DecoderStats stats_;
  std::vector<LaserTable> lasers_;
  std::vector<float> cos_azimuth_;  ///< by azimuth in 0.01 deg
  std::vector<float> sin_azimuth_;
  /// Per-point offset from the packet time [ns], by [dual][block][channel].
  std::array<std::array<std::array<std::int32_t, kVelodyneChannelsPerBlock>, kVelodyneBlocksPerPacket>, 2> time_offset_ns_{};
  /// Fraction of the block-to-block azimuth step at each channel's firing.
  std::array<float, kVelodyneChannelsPerBlock> azimuth_fraction_{};
  std::array<std::uint16_t, kVelodyneChannelsPerBlock> laser_of_channel_{};
  std::uint16_t min_angle_cdeg_ = 0;
  std::uint16_t max_angle_cdeg_ = 36000;
  float min_range_m_ = 0.0F;
  float max_range_m_ = 0.0F;
  float max_block_step_cdeg_ = 0.0F;
};

}  // namespace cooptraj::lidar
