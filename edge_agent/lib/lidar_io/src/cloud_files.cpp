// File helpers: PCD, KITTI .bin, calibration YAML.

#include "cooptraj/lidar_io/cloud_files.hpp"

#include <fstream>
#include <iterator>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar/kitti.hpp"
#include "cooptraj/log/logging.hpp"

namespace cooptraj::lidar_io {

lidar::PointCloud read_pcd_file(const std::filesystem::path& path, lidar::PcdReadStats* stats) {
  const std::string name = std::filesystem::absolute(path).lexically_normal().string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(name + ": is a directory, not a PCD file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(name + ": cannot open PCD file");
  lidar::PcdReadStats local;
  lidar::PcdReadStats& st = stats != nullptr ? *stats : local;
  auto cloud = lidar::read_pcd(in, &st);
  if (!cloud) throw IoError(name + ": " + cloud.status().to_string());
  if (st.skipped_lines > 0) {
    log::RateLimitedLogger warn(log::get("lidar"));
    for (const auto& p : st.problems) warn.warn("{}:{}: point skipped: {}", name, p.line, p.what);
    warn.warn("{}: {} malformed data lines skipped, {} points read", name, st.skipped_lines, cloud.value().points.size());
  }
  return std::move(cloud).value();
}

void write_pcd_file(const std::filesystem::path& path, const lidar::PointCloud& cloud, lidar::PcdEncoding encoding) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path.string() + ": cannot create PCD file");
  const Status s = lidar::write_pcd(out, cloud, encoding);
  out.close();
  if (!s || !out) throw IoError(path.string() + ": writing failed");
}

lidar::PointCloud read_kitti_bin_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open KITTI .bin file");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto cloud = lidar::parse_kitti_bin(bytes);
  if (!cloud) throw IoError(path.string() + ": " + cloud.status().to_string());
  return std::move(cloud).value();
}

void write_kitti_bin_file(const std::filesystem::path& path, const lidar::PointCloud& cloud) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError(path.string() + ": cannot create KITTI .bin file");
  const auto bytes = lidar::encode_kitti_bin(cloud);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw IoError(path.string() + ": writing failed");
}

lidar::Calibration load_calibration_file(const std::filesystem::path& path, lidar::VelodyneModel model) {
  const std::string name = std::filesystem::absolute(path).lexically_normal().string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(name + ": is a directory, not a calibration file");
  std::ifstream in(path);
  if (!in) throw IoError(name + ": cannot open calibration file");
  return lidar::parse_calibration_yaml(in, name, lidar::laser_count(model));
}

}  // namespace cooptraj::lidar_io
