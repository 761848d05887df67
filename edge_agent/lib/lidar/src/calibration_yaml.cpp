// Calibration YAML (velodyne_pointcloud / nebula layout) parsed with yaml-cpp.

#include <cmath>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "cooptraj/common/error.hpp"
#include "cooptraj/lidar/calibration.hpp"

namespace cooptraj::lidar {
namespace {

[[noreturn]] void fail(const std::string& source, const std::string& what) {
  throw ConfigError("calibration " + source + ": " + what);
}

template <typename T>
T read_scalar(const YAML::Node& node, const std::string& source, const std::string& key) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(source, "key '" + key + "' has a value of the wrong type");
  }
}

/// Physical bounds of one laser's corrections (Velodyne manuals and the published tables: azimuth
/// corrections of a few degrees, beams within +-90 deg, distance corrections of at most ~1.5 m
/// (HDL-64E), emitter offsets of centimetres, intensity 0..255).
struct Bound {
  const char* key;
  double LaserCorrection::*value;
  double min;
  double max;
};
constexpr double kPi = 3.14159265358979323846;
constexpr Bound kBounds[] = {
    {"rot_correction", &LaserCorrection::rot_correction_rad, -kPi, kPi},
    {"vert_correction", &LaserCorrection::vert_correction_rad, -kPi / 2, kPi / 2},
    {"dist_correction", &LaserCorrection::dist_correction_m, -10.0, 10.0},
    {"dist_correction_x", &LaserCorrection::dist_correction_x_m, -10.0, 10.0},
    {"dist_correction_y", &LaserCorrection::dist_correction_y_m, -10.0, 10.0},
    {"vert_offset_correction", &LaserCorrection::vert_offset_m, -1.0, 1.0},
    {"horiz_offset_correction", &LaserCorrection::horiz_offset_m, -1.0, 1.0},
    {"focal_distance", &LaserCorrection::focal_distance, -1.0e4, 1.0e4},
    {"focal_slope", &LaserCorrection::focal_slope, -100.0, 100.0},
    {"min_intensity", &LaserCorrection::min_intensity, 0.0, 255.0},
    {"max_intensity", &LaserCorrection::max_intensity, 0.0, 255.0},
};

/// Every correction of `c` finite and within its bounds; else one error naming the laser and key.
void check_bounds(const LaserCorrection& c, const std::string& source, const std::string& where) {
  for (const Bound& b : kBounds) {
    const double v = c.*(b.value);
    if (!std::isfinite(v) || v < b.min || v > b.max) {
      std::ostringstream msg;
      msg << where << " (laser_id " << c.laser_id << ")." << b.key << " is " << v << ", outside [" << b.min << ", "
          << b.max << "]";
      fail(source, msg.str());
    }
  }
  if (c.min_intensity > c.max_intensity) {
    fail(source, where + " (laser_id " + std::to_string(c.laser_id) + "): min_intensity above max_intensity");
  }
}

}  // namespace

Calibration parse_calibration_yaml(std::istream& in, const std::string& source_name, std::size_t expected_lasers) {
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    fail(source_name, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) fail(source_name, "top level is not a map");
  Calibration cal;
  long num_lasers = -1;
  bool have_lasers = false;
  for (const auto& item : root) {
    const auto key = item.first.as<std::string>();
    if (key == "distance_resolution") {
      cal.distance_resolution_m = read_scalar<double>(item.second, source_name, key);
      if (!(std::isfinite(cal.distance_resolution_m) && cal.distance_resolution_m > 0.0 &&
            cal.distance_resolution_m < 1.0)) {
        fail(source_name, "distance_resolution must be in (0, 1) m");
      }
    } else if (key == "num_lasers") {
      num_lasers = read_scalar<long>(item.second, source_name, key);
    } else if (key == "lasers") {
      have_lasers = true;
      if (!item.second.IsSequence()) fail(source_name, "'lasers' is not a list");
      std::set<int> seen;
      std::size_t index = 0;
      for (const auto& laser : item.second) {
        const std::string where = "lasers[" + std::to_string(index++) + "]";
        if (!laser.IsMap()) fail(source_name, where + " is not a map");
        LaserCorrection c;
        bool have_id = false;
        for (const auto& field : laser) {
          const auto name = field.first.as<std::string>();
          const std::string full = where + "." + name;
          auto d = [&]() { return read_scalar<double>(field.second, source_name, full); };
          if (name == "laser_id") {
            c.laser_id = read_scalar<int>(field.second, source_name, full);
            have_id = true;
          } else if (name == "rot_correction") {
            c.rot_correction_rad = d();
          } else if (name == "vert_correction") {
            c.vert_correction_rad = d();
          } else if (name == "dist_correction") {
            c.dist_correction_m = d();
          } else if (name == "dist_correction_x") {
            c.dist_correction_x_m = d();
          } else if (name == "dist_correction_y") {
            c.dist_correction_y_m = d();
          } else if (name == "two_pt_correction_available") {
            c.two_pt_correction_available = read_scalar<bool>(field.second, source_name, full);
          } else if (name == "vert_offset_correction") {
            c.vert_offset_m = d();
          } else if (name == "horiz_offset_correction") {
            c.horiz_offset_m = d();
          } else if (name == "focal_distance") {
            c.focal_distance = d();
          } else if (name == "focal_slope") {
            c.focal_slope = d();
          } else if (name == "min_intensity") {
            c.min_intensity = d();
          } else if (name == "max_intensity") {
            c.max_intensity = d();
          } else {
            fail(source_name, "unknown key '" + full + "'");
          }
        }
        if (!have_id) fail(source_name, where + " has no laser_id");
        if (c.laser_id < 0 || c.laser_id >= 128) fail(source_name, where + ".laser_id out of range");
        check_bounds(c, source_name, where);
        if (!seen.insert(c.laser_id).second) {
          fail(source_name, "duplicate laser_id " + std::to_string(c.laser_id));
        }
        cal.lasers.push_back(c);
      }
    } else {
      fail(source_name, "unknown key '" + key + "'");
    }
  }
  if (!have_lasers || cal.lasers.empty()) fail(source_name, "no 'lasers' list");
  if (num_lasers >= 0 && static_cast<std::size_t>(num_lasers) != cal.lasers.size()) {
    fail(source_name, "num_lasers is " + std::to_string(num_lasers) + " but 'lasers' has " +
                          std::to_string(cal.lasers.size()) + " entries");
  }
  if (expected_lasers != 0 && cal.lasers.size() != expected_lasers) {
    fail(source_name, "has " + std::to_string(cal.lasers.size()) + " lasers, the model has " +
                          std::to_string(expected_lasers));
  }
  cal.finalize();
  for (std::size_t i = 0; i < cal.lasers.size(); ++i) {
    if (cal.lasers[i].laser_id != static_cast<int>(i)) fail(source_name, "laser ids are not 0..n-1");
  }
  return cal;
}

}  // namespace cooptraj::lidar
