#include "cooptraj/gnss/sample.hpp"

#include <cmath>
#include <numbers>

namespace cooptraj::gnss {

const char* to_string(Protocol protocol) noexcept {
  switch (protocol) {
    case Protocol::kNovatelAscii: return "novatel-ascii";
    case Protocol::kNovatelBinary: return "novatel-binary";
    case Protocol::kNmea: return "nmea";
    case Protocol::kInsCsv: return "ins-csv";
    case Protocol::kRosbag: return "rosbag";
    case Protocol::kOxtsNcom: return "oxts-ncom";
  }
  return "unknown";
}

double enu_yaw_from_azimuth_deg(double azimuth_deg) noexcept {
  double yaw = std::numbers::pi / 2.0 - deg_to_rad(azimuth_deg);
  yaw = std::remainder(yaw, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (yaw <= -std::numbers::pi) yaw += 2.0 * std::numbers::pi;
  return yaw;
}

double azimuth_deg_from_enu_yaw(double yaw_rad) noexcept {
  double az = std::fmod(90.0 - rad_to_deg(yaw_rad), 360.0);
  if (az < 0) az += 360.0;
  if (az >= 360.0) az -= 360.0;
  return az;
}

}  // namespace cooptraj::gnss
