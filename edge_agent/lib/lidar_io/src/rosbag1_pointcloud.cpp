// ROS 1 bag reader for sensor_msgs/PointCloud2, over the cooptraj::ros1 adapter.

#include "cooptraj/lidar_io/rosbag1_pointcloud.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <utility>
#include <variant>

#include "cooptraj/ros1/bag.hpp"

namespace cooptraj::lidar_io {
namespace {

struct FieldRef {
  int offset = -1;
  std::uint8_t datatype = 0;
};

std::size_t datatype_size(std::uint8_t t) {
  switch (t) {
    case ros1::point_field::kInt8:
    case ros1::point_field::kUint8: return 1;
    case ros1::point_field::kInt16:
    case ros1::point_field::kUint16: return 2;
    case ros1::point_field::kInt32:
    case ros1::point_field::kUint32:
    case ros1::point_field::kFloat32: return 4;
    case ros1::point_field::kFloat64: return 8;
    default: return 0;
  }
}

double read_field(const std::uint8_t* p, std::uint8_t type, bool big_endian) {
  std::uint8_t b[8];
  const std::size_t n = datatype_size(type);
  std::memcpy(b, p, n);
  if (big_endian) std::reverse(b, b + n);
  switch (type) {
    case ros1::point_field::kInt8: return static_cast<std::int8_t>(b[0]);
    case ros1::point_field::kUint8: return b[0];
    case ros1::point_field::kInt16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case ros1::point_field::kUint16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case ros1::point_field::kInt32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case ros1::point_field::kUint32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case ros1::point_field::kFloat32: { float v; std::memcpy(&v, b, 4); return v; }
    case ros1::point_field::kFloat64: { double v; std::memcpy(&v, b, 8); return v; }
    default: return std::nan("");
  }
}

Result<lidar::PointCloud> convert(const ros1::PointCloud2& msg) {
  FieldRef x, y, z, intensity, ring, time;
  for (const auto& f : msg.fields) {
    FieldRef ref{static_cast<int>(f.offset), f.datatype};
    if (datatype_size(f.datatype) == 0 || f.offset + datatype_size(f.datatype) > msg.point_step) {
      return Status(StatusCode::kInvalidArgument, "PointCloud2 field '" + f.name + "' is outside the point");
    }
    if (f.name == "x") x = ref;
    else if (f.name == "y") y = ref;
    else if (f.name == "z") z = ref;
    else if (f.name == "intensity" || f.name == "i") intensity = ref;
    else if (f.name == "ring" || f.name == "channel") ring = ref;
    else if (f.name == "time" || f.name == "t" || f.name == "timestamp") time = ref;
  }
  if (x.offset < 0 || y.offset < 0 || z.offset < 0) return Status(StatusCode::kInvalidArgument, "PointCloud2 has no x y z");
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  if (msg.height > 0 && (static_cast<std::size_t>(msg.row_step) * msg.height > msg.data.size() ||
                         static_cast<std::size_t>(msg.point_step) * msg.width > msg.row_step)) {
    return Status(StatusCode::kTruncated, "PointCloud2 data is shorter than width x height");
  }
  lidar::PointCloud cloud;
  cloud.stamp_ns = msg.stamp_ns;
  cloud.points.reserve(n);
  const bool be = msg.is_bigendian;
  for (std::size_t row = 0; row < msg.height; ++row) {
    for (std::size_t col = 0; col < msg.width; ++col) {
      const std::uint8_t* p = msg.data.data() + row * msg.row_step + col * msg.point_step;
      lidar::LidarPoint q;
      q.x_m = static_cast<float>(read_field(p + x.offset, x.datatype, be));
      q.y_m = static_cast<float>(read_field(p + y.offset, y.datatype, be));
      q.z_m = static_cast<float>(read_field(p + z.offset, z.datatype, be));
      if (intensity.offset >= 0) q.intensity = static_cast<float>(read_field(p + intensity.offset, intensity.datatype, be));
      if (ring.offset >= 0) {
        const double r = read_field(p + ring.offset, ring.datatype, be);
        q.ring = r >= 0 && r < 65536 ? static_cast<std::uint16_t>(r) : 0;
      }
      q.stamp_ns = cloud.stamp_ns;
      if (time.offset >= 0) {
        const double t = read_field(p + time.offset, time.datatype, be);
        if (std::isfinite(t)) {
          const bool integer =
              time.datatype != ros1::point_field::kFloat32 && time.datatype != ros1::point_field::kFloat64;
          // Integer times are ns (Ouster "t"); float times are seconds, relative
          // unless they look like absolute epoch seconds.
          if (integer) q.stamp_ns += static_cast<TimestampNs>(t);
          else if (t > 1e8) q.stamp_ns = static_cast<TimestampNs>(std::llround(t * 1e9));
          else q.stamp_ns += static_cast<TimestampNs>(std::llround(t * 1e9));
        }
      }
      q.distance_m = std::sqrt(q.x_m * q.x_m + q.y_m * q.y_m + q.z_m * q.z_m);
      float az = std::atan2(-q.y_m, q.x_m) * 57.29577951F;
      if (az < 0.0F) az += 360.0F;
      q.azimuth_deg = std::isfinite(az) ? az : 0.0F;
      cloud.points.push_back(q);
    }
  }
  return cloud;
}

/// The PointCloud2 messages of `topic`, or of every PointCloud2 topic when it is empty.
ros1::BagQuery query_for(const std::string& topic) {
  ros1::BagQuery query;
  if (!topic.empty()) query.topics = {topic};
  query.types = {ros1::MessageType::kPointCloud2};
  return query;
}

}  // namespace

struct Rosbag1PointCloudReader::Impl {
  Impl(const std::filesystem::path& path, const ros1::BagQuery& query) : bag(path, query) {}
  ros1::BagReader bag;
};

bool is_rosbag1(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[13] = {};
  in.read(magic, 12);
  return in.gcount() == 12 && std::string(magic, 12) == "#ROSBAG V2.0";
}

Rosbag1PointCloudReader::Rosbag1PointCloudReader(const std::filesystem::path& path, const std::string& topic)
    : impl_(std::make_unique<Impl>(path, query_for(topic))) {}  // throws IoError naming the file

Rosbag1PointCloudReader::~Rosbag1PointCloudReader() = default;

std::size_t Rosbag1PointCloudReader::size() const noexcept { return impl_->bag.size(); }

std::optional<StampedCloud> Rosbag1PointCloudReader::next() {
  ros1::BagMessage m;
  for (;;) {
    const Result<bool> more = impl_->bag.next(m);
    if (more && !*more) return std::nullopt;
    // Bad: did not deserialise, or of another type (a topic selected by name).
    const auto* msg = more ? std::get_if<ros1::PointCloud2>(&m.message) : nullptr;
    if (msg == nullptr) {
      ++stats_.bad_messages;
      continue;
    }
    auto cloud = convert(*msg);
    if (!cloud) {
      ++stats_.bad_messages;
      continue;
    }
    StampedCloud out;
    out.topic = std::move(m.topic);
    out.record_ns = m.record_ns;
    out.cloud = std::move(cloud).value();
    ++stats_.messages;
    stats_.points += out.cloud.points.size();
    return out;
  }
}

}  // namespace cooptraj::lidar_io
