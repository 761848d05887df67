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
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>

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

/// Why the top-level records of a v2.0 bag do not fit in the file (a header
/// or data length past its end, a header field past the header's end), or
/// "" when they fit (or it is no v2.0 bag: rosbag_storage says what is wrong
/// then). rosbag_storage sizes its buffer by a record's claimed length before
/// reading it, so a few damaged bytes would make it allocate up to 4 GiB, and
/// ros::Header::parse reads a field of any claimed length. rosbag_storage also
/// seeks to the file header's index_pos and to each chunk info's chunk_pos:
/// those must be the start of a record checked here. The version line is read
/// as rosbag_storage reads it (sscanf "#ROS%s V%d.%d" into a 100-byte buffer:
/// "#ROSbag V2.0" is a v2.0 bag to it too, and a longer word would overrun
/// that buffer).
std::string record_length_problem(const std::filesystem::path& path) {
  // The fields (u32 length, name=value) of a record header, or of a connection record's data
  // (the connection header), must lie inside it.
  const auto split_fields = [](std::string_view bytes, std::vector<std::pair<std::string_view, std::string_view>>& fields,
                               const std::string& what) -> std::string {
    fields.clear();
    for (std::size_t field = 0; field < bytes.size();) {
      std::uint32_t field_length = 0;
      if (bytes.size() - field < 4) return what + " ends inside a field length";
      std::memcpy(&field_length, bytes.data() + field, 4);
      field += 4;
      if (field_length > bytes.size() - field) {
        return what + " has a field of " + std::to_string(field_length) + " bytes past its end";
      }
      const std::string_view text = bytes.substr(field, field_length);
      if (const std::size_t eq = text.find('='); eq != std::string_view::npos) {
        fields.emplace_back(text.substr(0, eq), text.substr(eq + 1));
      }
      field += field_length;
    }
    return "";
  };
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("#ROS", 0) != 0) return "";
  const std::size_t word = line.find_first_of(" \t\n\v\f\r", 4);
  if ((word == std::string::npos ? line.size() : word) - 4 >= 100) {
    return "the version line's word is longer than rosbag_storage's 100-byte buffer";
  }
  char kind[100] = {};
  int major = 0, minor = 0;
  if (std::sscanf(line.c_str(), "#ROS%99s V%d.%d", kind, &major, &minor) != 3 || major * 100 + minor != 200) {
    return "";  // not what rosbag_storage reads as version 200
  }
  in.clear();
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  std::uint64_t at = std::min<std::uint64_t>(line.size() + 1, size);
  std::vector<std::uint64_t> starts;                         // of every record, ascending
  std::vector<std::pair<std::uint64_t, std::string>> seeks;  // positions rosbag_storage seeks to
  std::string header;
  std::vector<std::pair<std::string_view, std::string_view>> fields;
  char op = 0;
  while (at < size) {
    starts.push_back(at);
    const std::string where = " at byte " + std::to_string(at);
    for (const char* part : {"header", "data"}) {
      std::uint32_t length = 0;
      in.seekg(static_cast<std::streamoff>(at));
      if (size - at < 4 || !in.read(reinterpret_cast<char*>(&length), 4)) return "record" + where + " is cut off";
      at += 4;
      if (length > size - at) {
        return "record " + std::string(part) + where + " claims " + std::to_string(length) + " bytes, " +
               std::to_string(size - at) + " are left";
      }
      if (std::string_view(part) == "header") {
        header.assign(length, '\0');
        if (!in.read(header.data(), static_cast<std::streamsize>(length))) return "record header" + where + " is cut off";
        if (std::string p = split_fields(header, fields, "record header" + where); !p.empty()) return p;
        op = 0;
        for (const auto& [name, value] : fields) {
          if (name == "op" && value.size() == 1) op = value[0];
        }
        // File header (op 3): index_pos; chunk info (op 6): chunk_pos (u64 each).
        for (const auto& [name, value] : fields) {
          if (((op == 0x03 && name == "index_pos") || (op == 0x06 && name == "chunk_pos")) && value.size() == 8) {
            std::uint64_t pos = 0;
            std::memcpy(&pos, value.data(), 8);
            if (pos != 0) seeks.emplace_back(pos, std::string(name) + " of the record" + where);
          }
        }
      }
      if (std::string_view(part) == "data" && op == 0x07) {  // a connection: its data is a header too
        std::string data(length, '\0');
        if (!in.read(data.data(), static_cast<std::streamsize>(length))) return "record data" + where + " is cut off";
        std::vector<std::pair<std::string_view, std::string_view>> connection;
        if (std::string p = split_fields(data, connection, "connection header" + where); !p.empty()) return p;
      }
      at += length;
    }
  }
  for (const auto& [pos, what] : seeks) {
    if (!std::binary_search(starts.begin(), starts.end(), pos)) {
      return what + " (" + std::to_string(pos) + ") is not the start of a record";
    }
  }
  return "";
}

struct BagReader::Impl {
  rosbag::Bag bag;
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it;
  std::vector<MessageType> types;  ///< converted

  [[nodiscard]] bool converts(MessageType type) const {
    return std::find(types.begin(), types.end(), type) != types.end();
  }
};

BagReader::BagReader(const std::filesystem::path& path, const BagQuery& query) : impl_(std::make_unique<Impl>()) {
  impl_->types = query.types;
  if (const std::string problem = record_length_problem(path); !problem.empty()) {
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
  Status status;
  try {
    bool converted = true;
    if (out.datatype == type_name(MessageType::kPointCloud2) && impl_->converts(MessageType::kPointCloud2)) {
      converted = instantiate_into<sensor_msgs::PointCloud2>(m, out);
    } else if (out.datatype == type_name(MessageType::kNavSatFix) && impl_->converts(MessageType::kNavSatFix)) {
      converted = instantiate_into<sensor_msgs::NavSatFix>(m, out);
    } else if (out.datatype == type_name(MessageType::kImu) && impl_->converts(MessageType::kImu)) {
      converted = instantiate_into<sensor_msgs::Imu>(m, out);
    }
    if (!converted) {
      status = Status(StatusCode::kInvalidArgument,
                      out.topic + ": " + out.datatype + " does not deserialise (type or md5 mismatch)");
    }
  } catch (const std::exception& e) {
    status = Status(StatusCode::kInvalidArgument, out.topic + ": " + out.datatype + ": " + e.what());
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
