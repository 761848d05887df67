// C++17 translation unit: the only one that includes ROS 1 headers.
#include "rosbag_raw.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>

namespace cooptraj::gnss_io::detail {
namespace {
std::int64_t to_ns(const ros::Time& t) {
  return static_cast<std::int64_t>(t.sec) * 1000000000LL + static_cast<std::int64_t>(t.nsec);
}
}  // namespace

struct RawBagReader::Impl {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
};

RawBagReader::RawBagReader(const std::string& path, const std::vector<std::string>& topics, bool read_imu)
    : impl_(std::make_unique<Impl>()) {
  impl_->bag.open(path, rosbag::bagmode::Read);
  if (topics.empty()) {
    std::vector<std::string> types = {"sensor_msgs/NavSatFix"};
    if (read_imu) types.emplace_back("sensor_msgs/Imu");
    impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TypeQuery(types));
  } else {
    impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(topics));
  }
  impl_->it = impl_->view->begin();
}

RawBagReader::~RawBagReader() = default;

int RawBagReader::next(RawNavMessage& out) {
  while (impl_->it != impl_->view->end()) {
    const rosbag::MessageInstance& m = *impl_->it;
    try {
      out = RawNavMessage{};
      out.record_ns = to_ns(m.getTime());
      if (m.getDataType() == "sensor_msgs/NavSatFix") {
        const auto fix = m.instantiate<sensor_msgs::NavSatFix>();
        ++impl_->it;
        if (!fix) return -1;
        out.kind = RawNavMessage::Kind::kNavSatFix;
        out.stamp_ns = to_ns(fix->header.stamp);
        out.status = fix->status.status;
        out.latitude = fix->latitude;
        out.longitude = fix->longitude;
        out.altitude = fix->altitude;
        for (std::size_t i = 0; i < 9; ++i) out.position_covariance[i] = fix->position_covariance[i];
        out.covariance_type = fix->position_covariance_type;
        return 1;
      }
      if (m.getDataType() == "sensor_msgs/Imu") {
        const auto imu = m.instantiate<sensor_msgs::Imu>();
        ++impl_->it;
        if (!imu) return -1;
        out.kind = RawNavMessage::Kind::kImu;
        out.stamp_ns = to_ns(imu->header.stamp);
        out.qx = imu->orientation.x;
        out.qy = imu->orientation.y;
        out.qz = imu->orientation.z;
        out.qw = imu->orientation.w;
        for (std::size_t i = 0; i < 9; ++i) out.orientation_covariance[i] = imu->orientation_covariance[i];
        out.wx = imu->angular_velocity.x;
        out.wy = imu->angular_velocity.y;
        out.wz = imu->angular_velocity.z;
        out.angular_velocity_cov0 = imu->angular_velocity_covariance[0];
        out.ax = imu->linear_acceleration.x;
        out.ay = imu->linear_acceleration.y;
        out.az = imu->linear_acceleration.z;
        out.linear_acceleration_cov0 = imu->linear_acceleration_covariance[0];
        return 1;
      }
      ++impl_->it;  // a topic of another type selected by name
    } catch (const std::exception&) {
      ++impl_->it;
      return -1;
    }
  }
  return 0;
}

}  // namespace cooptraj::gnss_io::detail
