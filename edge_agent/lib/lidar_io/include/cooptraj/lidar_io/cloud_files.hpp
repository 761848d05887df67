#pragma once
/// @file cloud_files.hpp
/// File helpers around the pure codecs: PCD and KITTI .bin files, and the
/// calibration YAML. Each throws cooptraj::IoError (or ConfigError for a bad
/// calibration) with the file name in the message.

#include <filesystem>

#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/lidar/pcd.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar_io {

/// Reads a PCD file. Skipped ascii lines are logged (rate-limited, logger "lidar") with the
/// file and line, and counted in `stats` when given; errors name the file's absolute path.
lidar::PointCloud read_pcd_file(const std::filesystem::path& path, lidar::PcdReadStats* stats = nullptr);
/// Writes a PCD file (creates or replaces it).
void write_pcd_file(const std::filesystem::path& path, const lidar::PointCloud& cloud, lidar::PcdEncoding encoding);
/// Reads a KITTI velodyne .bin file.
lidar::PointCloud read_kitti_bin_file(const std::filesystem::path& path);
/// Writes a KITTI velodyne .bin file.
void write_kitti_bin_file(const std::filesystem::path& path, const lidar::PointCloud& cloud);
/// Loads a calibration YAML for `model` (laser count checked).
lidar::Calibration load_calibration_file(const std::filesystem::path& path, lidar::VelodyneModel model);

}  // namespace cooptraj::lidar_io
