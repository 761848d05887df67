// ROS 1 bag reader for sensor_msgs/NavSatFix and sensor_msgs/Imu, over the cooptraj::ros1 adapter.

#include "cooptraj/gnss_io/rosbag_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <variant>

#include "cooptraj/common/error.hpp"
#include "cooptraj/ros1/bag.hpp"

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

/// NavSatFix and Imu of the topics named (read_imu does not apply to them),
/// else of every NavSatFix topic and, with read_imu, every Imu topic.
ros1::BagQuery query_for(const RosbagReaderConfig& config) {
  ros1::BagQuery query;
  query.topics = config.topics;
  query.types = {ros1::MessageType::kNavSatFix};
  if (config.read_imu || !config.topics.empty()) query.types.push_back(ros1::MessageType::kImu);
  return query;
}

}  // namespace

struct RosbagGnssReader::Impl {
  Impl(const std::filesystem::path& path, const ros1::BagQuery& query) : bag(path, query) {}
  ros1::BagReader bag;
};

bool is_rosbag1(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[13] = {};
  in.read(magic, 13);
  return in.gcount() == 13 && std::string_view(magic, 13) == "#ROSBAG V2.0\n";
}

RosbagGnssReader::RosbagGnssReader(const std::filesystem::path& path, RosbagReaderConfig config) {
  if (!is_rosbag1(path)) throw IoError(path.string() + ": not a ROS 1 bag (no '#ROSBAG V2.0' magic)");
  impl_ = std::make_unique<Impl>(path, query_for(config));  // throws IoError naming the file
}

RosbagGnssReader::~RosbagGnssReader() = default;

std::optional<gnss::GnssSample> RosbagGnssReader::next() {
  namespace content = gnss::content;
  ros1::BagMessage m;
  for (;;) {
    const Result<bool> more = impl_->bag.next(m);
    if (!more) {  // did not deserialise
      ++stats_.malformed;
      continue;
    }
    if (!*more) return std::nullopt;
    gnss::GnssSample s;
    s.protocol = gnss::Protocol::kRosbag;
    s.has_receive_time = true;
    s.receive_stamp_ns = m.record_ns;
    if (const auto* fix = std::get_if<ros1::NavSatFix>(&m.message)) {
      s.has_sensor_time = fix->stamp_ns != 0;
      s.sensor_stamp_ns = fix->stamp_ns;
      if (!std::isfinite(fix->latitude_deg) || !std::isfinite(fix->longitude_deg) ||
          std::abs(fix->latitude_deg) > 90.0) {
        ++stats_.malformed;
        continue;
      }
      s.message = "NavSatFix";
      s.latitude_deg = fix->latitude_deg;
      s.longitude_deg = fix->longitude_deg;
      s.height_m = std::isfinite(fix->altitude_m) ? fix->altitude_m : gnss::kNaN;
      s.content |= content::kPosition;
      if (fix->position_covariance_type != 0) {  // COVARIANCE_TYPE_UNKNOWN
        std::copy(fix->position_covariance_m2.begin(), fix->position_covariance_m2.end(),
                  s.position_covariance_enu_m2.begin());
        s.content |= content::kPositionCovariance;
      }
      s.fix_quality = fix_of(fix->status);
      ++stats_.navsatfix;
      return s;
    }
    const auto* imu = std::get_if<ros1::Imu>(&m.message);
    if (imu == nullptr) continue;  // a topic of another type selected by name
    s.has_sensor_time = imu->stamp_ns != 0;
    s.sensor_stamp_ns = imu->stamp_ns;
    s.message = "Imu";
    if (imu->orientation_covariance[0] != -1.0) {
      const ros1::Quaternion& q = imu->orientation;
      const double n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
      if (std::isfinite(n) && n > 0.5) {
        const double w = q.w / n, x = q.x / n, y = q.y / n, z = q.z / n;
        s.roll_rad = std::atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y));
        s.pitch_rad = std::asin(std::clamp(2 * (w * y - z * x), -1.0, 1.0));
        s.yaw_rad = std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
        s.content |= content::kAttitude;
        std::copy(imu->orientation_covariance.begin(), imu->orientation_covariance.end(),
                  s.attitude_covariance_rad2.begin());
        if (imu->orientation_covariance[0] > 0) s.content |= content::kAttitudeCovariance;
      }
    }
    const ros1::Vector3& w = imu->angular_velocity_rps;
    if (imu->angular_velocity_covariance[0] != -1.0 && std::isfinite(w.x + w.y + w.z)) {
      s.angular_rate_rps[0] = w.x;
      s.angular_rate_rps[1] = w.y;
      s.angular_rate_rps[2] = w.z;
      s.content |= content::kAngularRate;
    }
    const ros1::Vector3& a = imu->linear_acceleration_mps2;
    if (imu->linear_acceleration_covariance[0] != -1.0 && std::isfinite(a.x + a.y + a.z)) {
      s.acceleration_mps2[0] = a.x;
      s.acceleration_mps2[1] = a.y;
      s.acceleration_mps2[2] = a.z;
      s.content |= content::kAcceleration;
    }
    ++stats_.imu;
    return s;
  }
}

}  // namespace cooptraj::gnss_io
