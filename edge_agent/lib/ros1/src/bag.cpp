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
#include <cstring>
#include <exception>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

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

/// Why the serialised sensor_msgs/PointCloud2 in `bytes` claims more than it holds, or "" when it fits.
/// ros::serialization resizes a vector to its claimed length before it checks the bytes left, so one
/// damaged length (of `fields` or `data`) allocated hundreds of gigabytes (found by fuzz_ros1_bag).
std::string cloud_layout_problem(const std::vector<std::uint8_t>& bytes) {
  std::size_t at = 0;
  const auto skip = [&](std::size_t n) {
    if (n > bytes.size() - at) return false;
    at += n;
    return true;
  };
  const auto length = [&](std::uint32_t& n) {
    if (bytes.size() - at < 4) return false;
    std::memcpy(&n, bytes.data() + at, 4);
    at += 4;
    return true;
  };
  std::uint32_t n = 0, fields = 0;
  // header (seq, stamp, frame_id), height, width
  if (!skip(12) || !length(n) || !skip(n) || !skip(8)) return "the header or the sizes are cut off";
  if (!length(fields)) return "the field count is cut off";
  // Each field: name, offset (4), datatype (1), count (4): at least 13 bytes.
  if (fields > (bytes.size() - at) / 13) return std::to_string(fields) + " fields claimed, the message holds fewer";
  for (std::uint32_t i = 0; i < fields; ++i) {
    if (!length(n) || !skip(n) || !skip(9)) return "field " + std::to_string(i) + " is cut off";
  }
  // is_bigendian (1), point_step, row_step, data, is_dense (1)
  if (!skip(9) || !length(n)) return "the point layout is cut off";
  if (n > bytes.size() - at) {
    return std::to_string(n) + " data bytes claimed, " + std::to_string(bytes.size() - at) + " left";
  }
  return "";
}

/// Deserialises `m` as `RosType` into `out`; false when the connection's type or md5 does not match.
/// The message's bytes are copied out of rosbag_storage's buffer (their size is its record's, inside a
/// chunk BagLayout checked) and a point cloud's lengths checked before ros::serialization reads them.
template <typename RosType>
bool instantiate_into(const rosbag::MessageInstance& m, BagMessage& out) {
  if (!m.isType<RosType>()) return false;
  std::vector<std::uint8_t> bytes(m.size());
  // (ros::serialization would read an empty message through a null pointer: found by fuzz_ros1_bag.)
  if (bytes.empty()) throw std::runtime_error("the message has no bytes");
  ros::serialization::OStream copy(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(copy);
  if constexpr (std::is_same_v<RosType, sensor_msgs::PointCloud2>) {
    if (const std::string problem = cloud_layout_problem(bytes); !problem.empty()) throw std::runtime_error(problem);
  }
  RosType msg;
  ros::serialization::IStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(in, msg);
  out.message = convert(msg);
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
