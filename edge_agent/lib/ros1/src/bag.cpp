// The one C++17 translation unit that includes ROS 1 headers (see bag.hpp):
// rosbag_storage opens and indexes the bag, the messages are copied into
// CoopTraj's plain structs here and nowhere else.

#include "cooptraj/ros1/bag.hpp"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>
#include <utility>

#include "bag_layout.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::ros1 {
namespace {

TimestampNs to_ns(const ros::Time& t) {
  return static_cast<TimestampNs>(t.sec) * 1'000'000'000LL + static_cast<TimestampNs>(t.nsec);
}

template <typename Array>
std::array<double, 9> to_array(const Array& a) {
  std::array<double, 9> out{};
  std::copy(a.begin(), a.end(), out.begin());
  return out;
}

Vector3 to_vector(const geometry_msgs::Vector3& v) { return Vector3{v.x, v.y, v.z}; }

PointCloud2 convert(sensor_msgs::PointCloud2& msg) {
  PointCloud2 out;
  out.stamp_ns = to_ns(msg.header.stamp);
  out.frame_id = msg.header.frame_id;
  out.height = msg.height;
  out.width = msg.width;
  out.fields.reserve(msg.fields.size());
  for (const auto& f : msg.fields) out.fields.push_back(PointField{f.name, f.offset, f.datatype, f.count});
  out.is_bigendian = msg.is_bigendian != 0;
  out.point_step = msg.point_step;
  out.row_step = msg.row_step;
  out.data = std::move(msg.data);
  out.is_dense = msg.is_dense != 0;
  return out;
}

NavSatFix convert(const sensor_msgs::NavSatFix& msg) {
  NavSatFix out;
  out.stamp_ns = to_ns(msg.header.stamp);
  out.frame_id = msg.header.frame_id;
  out.status = msg.status.status;
  out.service = msg.status.service;
  out.latitude_deg = msg.latitude;
  out.longitude_deg = msg.longitude;
  out.altitude_m = msg.altitude;
  out.position_covariance_m2 = to_array(msg.position_covariance);
  out.position_covariance_type = msg.position_covariance_type;
  return out;
}

Imu convert(const sensor_msgs::Imu& msg) {
  Imu out;
  out.stamp_ns = to_ns(msg.header.stamp);
  out.frame_id = msg.header.frame_id;
  out.orientation = Quaternion{msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w};
  out.orientation_covariance = to_array(msg.orientation_covariance);
  out.angular_velocity_rps = to_vector(msg.angular_velocity);
  out.angular_velocity_covariance = to_array(msg.angular_velocity_covariance);
  out.linear_acceleration_mps2 = to_vector(msg.linear_acceleration);
  out.linear_acceleration_covariance = to_array(msg.linear_acceleration_covariance);
  return out;
}

/// Deserialises `m` as `RosType` into `out`; false when rosbag_storage gives
/// no message (the connection's type or md5 does not match).
template <typename RosType>
bool instantiate_into(const rosbag::MessageInstance& m, BagMessage& out) {
  const boost::shared_ptr<RosType> msg = m.instantiate<RosType>();
  if (!msg) return false;
  out.message = convert(*msg);
  return true;
}

}  // namespace

std::string_view type_name(MessageType type) noexcept {
  switch (type) {
    case MessageType::kPointCloud2: return "sensor_msgs/PointCloud2";
    case MessageType::kNavSatFix: return "sensor_msgs/NavSatFix";
    case MessageType::kImu: return "sensor_msgs/Imu";
  }
  return "";
}

struct BagReader::Impl {
  detail::BagLayout layout;  ///< checked before rosbag_storage reads what it names
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
  std::vector<MessageType> types;  ///< converted
};

BagReader::BagReader(const std::filesystem::path& path, const BagQuery& query) : impl_(std::make_unique<Impl>()) {
  impl_->types = query.types;
  if (const std::string problem = impl_->layout.read(path); !problem.empty()) {
    throw IoError(path.string() + ": not a readable ROS 1 bag: " + problem);
  }
  try {
    impl_->bag.open(path.string(), rosbag::bagmode::Read);
    if (query.topics.empty()) {
      std::vector<std::string> names;
      for (const MessageType t : query.types) names.emplace_back(type_name(t));
      impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TypeQuery(names));
    } else {
      impl_->view = std::make_unique<rosbag::View>(impl_->bag, rosbag::TopicQuery(query.topics));
    }
    impl_->it = impl_->view->begin();
  } catch (const std::exception& e) {
    throw IoError(path.string() + ": not a readable ROS 1 bag: " + e.what());
  }
}

BagReader::~BagReader() = default;

std::size_t BagReader::size() const noexcept { return impl_->view->size(); }

Result<bool> BagReader::next(BagMessage& out) {
  if (impl_->it == impl_->view->end()) return false;
  const rosbag::MessageInstance& m = *impl_->it;
  out = BagMessage{};
  out.topic = m.getTopic();
  out.record_ns = to_ns(m.getTime());
  out.datatype = m.getDataType();
  // The type converted, if any.
  const MessageType* type = nullptr;
  for (const MessageType& t : impl_->types) {
    if (out.datatype == type_name(t)) type = &t;
  }
  Status status;
  if (type != nullptr) {
    if (const std::string problem = impl_->layout.message_problem(out.topic, out.record_ns); !problem.empty()) {
      status = Status(StatusCode::kInvalidArgument, out.topic + ": " + out.datatype + ": " + problem);
    } else {
      try {
        bool converted = false;
        switch (*type) {
          case MessageType::kPointCloud2: converted = instantiate_into<sensor_msgs::PointCloud2>(m, out); break;
          case MessageType::kNavSatFix: converted = instantiate_into<sensor_msgs::NavSatFix>(m, out); break;
          case MessageType::kImu: converted = instantiate_into<sensor_msgs::Imu>(m, out); break;
        }
        if (!converted) {
          status = Status(StatusCode::kInvalidArgument,
                          out.topic + ": " + out.datatype + " does not deserialise (type or md5 mismatch)");
        }
      } catch (const std::exception& e) {
        status = Status(StatusCode::kInvalidArgument, out.topic + ": " + out.datatype + ": " + e.what());
      }
    }
  }
  // `m` refers into the iterator: nothing reads it past this point.
  try {
    ++impl_->it;
  } catch (const std::exception&) {
    impl_->it = impl_->view->end();  // the index cannot be walked further: the end
  }
  if (!status) return status;
  return true;
}

}  // namespace cooptraj::ros1
