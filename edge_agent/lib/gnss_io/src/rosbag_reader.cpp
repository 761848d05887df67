#include "cooptraj/gnss_io/rosbag_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "cooptraj/common/error.hpp"
#include "rosbag_raw.hpp"

namespace cooptraj::gnss_io {
namespace {

// sensor_msgs/NavSatStatus: NO_FIX -1, FIX 0, SBAS_FIX 1, GBAS_FIX 2.
FixQuality fix_of(int status) {
  switch (status) {
    case 0: return FixQuality::kSingle;
    case 1:
    case 2: return FixQuality::kDgps;
    default: return FixQuality::kNone;
  }
}

}  // namespace

struct RosbagGnssReader::Impl {
  std::unique_ptr<detail::RawBagReader> raw;
};

bool is_rosbag1(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[13] = {};
  in.read(magic, 13);
  return in.gcount() == 13 && std::string_view(magic, 13) == "#ROSBAG V2.0\n";
}

RosbagGnssReader::RosbagGnssReader(const std::filesystem::path& path, RosbagReaderConfig config)
    : impl_(std::make_unique<Impl>()) {
  if (!is_rosbag1(path)) throw IoError(path.string() + ": not a ROS 1 bag (no '#ROSBAG V2.0' magic)");
  try {
    impl_->raw = std::make_unique<detail::RawBagReader>(path.string(), config.topics, config.read_imu);
  } catch (const std::exception& e) {
    throw IoError(path.string() + ": not a readable ROS 1 bag: " + e.what());
  }
}

RosbagGnssReader::~RosbagGnssReader() = default;

std::optional<gnss::GnssSample> RosbagGnssReader::next() {
  namespace content = gnss::content;
  detail::RawNavMessage m;
  for (;;) {
    const int r = impl_->raw->next(m);
    if (r == 0) return std::nullopt;
    if (r < 0) {
      ++stats_.malformed;
      continue;
    }
    gnss::GnssSample s;
    s.protocol = gnss::Protocol::kRosbag;
    s.has_receive_time = true;
    s.receive_stamp_ns = m.record_ns;
    s.has_sensor_time = m.stamp_ns != 0;
    s.sensor_stamp_ns = m.stamp_ns;
    if (m.kind == detail::RawNavMessage::Kind::kNavSatFix) {
      if (!std::isfinite(m.latitude) || !std::isfinite(m.longitude) || std::abs(m.latitude) > 90.0) {
        ++stats_.malformed;
        continue;
      }
      s.message = "NavSatFix";
      s.latitude_deg = m.latitude;
      s.longitude_deg = m.longitude;
      s.height_m = std::isfinite(m.altitude) ? m.altitude : gnss::kNaN;
      s.content |= content::kPosition;
      if (m.covariance_type != 0) {  // COVARIANCE_TYPE_UNKNOWN
        std::copy(m.position_covariance.begin(), m.position_covariance.end(), s.position_covariance_enu_m2.begin());
        s.content |= content::kPositionCovariance;
      }
      s.fix_quality = fix_of(m.status);
      ++stats_.navsatfix;
      return s;
    }
    s.message = "Imu";
    if (m.orientation_covariance[0] != -1.0) {
      const double n = std::sqrt(m.qw * m.qw + m.qx * m.qx + m.qy * m.qy + m.qz * m.qz);
      if (std::isfinite(n) && n > 0.5) {
        const double w = m.qw / n, x = m.qx / n, y = m.qy / n, z = m.qz / n;
        s.roll_rad = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
        s.pitch_rad = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
        s.yaw_rad = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
        s.content |= content::kAttitude;
        std::copy(m.orientation_covariance.begin(), m.orientation_covariance.end(), s.attitude_covariance_rad2.begin());
        if (m.orientation_covariance[0] > 0) s.content |= content::kAttitudeCovariance;
      }
    }
    if (m.angular_velocity_cov0 != -1.0 && std::isfinite(m.wx + m.wy + m.wz)) {
      s.angular_rate_rps[0] = m.wx;
      s.angular_rate_rps[1] = m.wy;
      s.angular_rate_rps[2] = m.wz;
      s.content |= content::kAngularRate;
    }
    if (m.linear_acceleration_cov0 != -1.0 && std::isfinite(m.ax + m.ay + m.az)) {
      s.acceleration_mps2[0] = m.ax;
      s.acceleration_mps2[1] = m.ay;
      s.acceleration_mps2[2] = m.az;
      s.content |= content::kAcceleration;
    }
    ++stats_.imu;
    return s;
  }
}

}  // namespace cooptraj::gnss_io
