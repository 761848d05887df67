#pragma once
/// @file calibration.hpp
/// Velodyne models and their per-laser calibration: built-in defaults from the
/// published tables (Velodyne user manuals: VLP-16 63-9243, VLP-32C 63-9325,
/// HDL-32E 63-9113) or a calibration YAML in the velodyne_pointcloud / nebula
/// layout (`lasers: [{laser_id, rot_correction, vert_correction, ...}]`,
/// `num_lasers`, `distance_resolution`; angles in rad, lengths in m).

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cooptraj::lidar {

/// Supported Velodyne sensors.
enum class VelodyneModel : std::uint8_t { kVlp16, kVlp32c, kHdl32e };

/// "vlp16", "vlp32c", "hdl32e".
const char* to_string(VelodyneModel model) noexcept;
/// Parses "vlp16" / "vlp32c" / "hdl32e" (case-insensitive; also "VLP16", "VLP32", "HDL32").
std::optional<VelodyneModel> parse_model(std::string_view name) noexcept;
/// The product id byte (packet byte 1205) a sensor of this model reports:
/// 0x21 HDL-32E, 0x22 VLP-16, 0x28 VLP-32C.
std::uint8_t product_id(VelodyneModel model) noexcept;

/// Correction of one laser. Conventions as velodyne_pointcloud / nebula:
/// corrected azimuth = azimuth - rot_correction; elevation = vert_correction.
struct LaserCorrection {
  int laser_id = 0;                    ///< channel index in the packet
  double rot_correction_rad = 0.0;     ///< azimuth correction [rad]
  double vert_correction_rad = 0.0;    ///< elevation of the beam [rad]
  double dist_correction_m = 0.0;      ///< added to every non-zero range [m]
  bool two_pt_correction_available = false;
  double dist_correction_x_m = 0.0;    ///< two-point correction at the x reference [m]
  double dist_correction_y_m = 0.0;    ///< two-point correction at the y reference [m]
  double vert_offset_m = 0.0;          ///< vertical offset of the emitter [m]
  double horiz_offset_m = 0.0;         ///< horizontal offset of the emitter [m]
  double focal_distance = 0.0;         ///< intensity focal distance (raw units), 0 = none
  double focal_slope = 0.0;            ///< intensity focal slope, 0 = none
  double min_intensity = 0.0;
  double max_intensity = 255.0;
  int ring = -1;                       ///< filled by finalize(): 0 = lowest beam
};

/// The calibration of one sensor.
struct Calibration {
  double distance_resolution_m = 0.002;  ///< one distance unit [m]
  std::vector<LaserCorrection> lasers;    ///< indexed by laser_id

  /// Sorts by laser_id and assigns rings by ascending elevation.
  void finalize();
};

/// Built-in calibration of `model` from the published tables.
Calibration default_calibration(VelodyneModel model);

/// Parses a calibration YAML from `in`. Throws cooptraj::ConfigError naming
/// `source_name` and the key on a missing / mistyped key, a duplicate or
/// out-of-range laser_id, or a laser count that does not match `expected_lasers`
/// (when non-zero).
Calibration parse_calibration_yaml(std::istream& in, const std::string& source_name,
                                   std::size_t expected_lasers = 0);

/// Number of lasers of a model (16 or 32).
std::size_t laser_count(VelodyneModel model) noexcept;

}  // namespace cooptraj::lidar
