// The ROS 2 message package idl/ros2/cooptraj_msgs against the IDL the DDS
// layer is generated from: the same messages, fields in the same order with
// the same types and bounds (IDL -> ROS 2 type mapping of rosidl), and the
// CDR of a sample serialised by the generated IDL types read back field by
// field with the .msg descriptions and written again byte for byte. The
// parsers and the CDR walker here are this test's own, written from the two
// languages' rules (ROS 2 interface definitions, OMG CDR / XCDR1).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cooptraj/dds/dds.hpp"
#include "sample_messages.hpp"

namespace cooptraj {
namespace {

namespace fs = std::filesystem;

const fs::path kRoot = fs::path(COOPTRAJ_SOURCE_DIR);
const fs::path kMsgDir = kRoot / "idl/ros2/cooptraj_msgs/msg";

/// One field: ROS 2 type ("float64", "MessageHeader"), name, array size (0 = none, -1 = unbounded sequence).
struct Field {
  std::string type;
  std::string name;
  int array = 0;
  bool operator==(const Field&) const = default;
};
using Message = std::vector<Field>;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The IDL's structs with their member types mapped to ROS 2 names (rosidl's table).
std::map<std::string, Message> parse_idl(const std::string& text) {
  static const std::map<std::string, std::string> kMap = {
      {"string", "string"},  {"long long", "int64"},  {"unsigned long long", "uint64"}, {"long", "int32"},
      {"unsigned long", "uint32"}, {"double", "float64"}, {"float", "float32"}, {"octet", "uint8"},
      {"boolean", "bool"},   {"short", "int16"},      {"unsigned short", "uint16"}};
  std::string code;  // without comments
  for (std::istringstream in(text); !in.eof();) {
    std::string line;
    std::getline(in, line);
    code += line.substr(0, line.find("//")) + "\n";
  }
  std::map<std::string, Message> out;
  const std::regex structs(R"(struct\s+(\w+)\s*\{([^}]*)\};)");
  for (std::sregex_iterator it(code.begin(), code.end(), structs), end; it != end; ++it) {
    Message m;
    std::istringstream body((*it)[2].str());
    for (std::string member; std::getline(body, member, ';');) {
      std::smatch f;
      const std::string t = std::regex_replace(member, std::regex(R"(\s+)"), " ");
      if (std::regex_match(t, f, std::regex(R"(\s*sequence<\s*([\w ]+?)\s*>\s+(\w+)\s*)"))) {
        const std::string e = f[1].str();
        m.push_back({kMap.count(e) ? kMap.at(e) : e, f[2].str(), -1});
      } else if (std::regex_match(t, f, std::regex(R"(\s*([\w ]+?)\s+(\w+)\s*(\[(\d+)\])?\s*)"))) {
        const std::string e = f[1].str();
        m.push_back({kMap.count(e) ? kMap.at(e) : e, f[2].str(), f[4].matched ? std::stoi(f[4].str()) : 0});
      }
    }
    out[(*it)[1].str()] = m;
  }
  return out;
}

/// A .msg file: "type name" lines, '#' comments, T[N] arrays and T[] sequences.
Message parse_msg(const std::string& text) {
  Message m;
  for (std::istringstream in(text); !in.eof();) {
    std::string line;
    std::getline(in, line);
    line = line.substr(0, line.find('#'));
    std::smatch f;
    if (!std::regex_match(line, f, std::regex(R"(\s*(\w+)(\[(\d*)\])?\s+([a-z][a-z0-9_]*)\s*)"))) {
      EXPECT_TRUE(std::regex_match(line, std::regex(R"(\s*)"))) << "not a field: '" << line << "'";
      continue;
    }
    m.push_back({f[1].str(), f[4].str(), !f[2].matched ? 0 : (f[3].str().empty() ? -1 : std::stoi(f[3].str()))});
  }
  return m;
}

std::map<std::string, Message> msg_files() {
  std::map<std::string, Message> out;
  for (const auto& entry : fs::directory_iterator(kMsgDir)) {
    if (entry.path().extension() == ".msg") out[entry.path().stem().string()] = parse_msg(read(entry.path()));
  }
  return out;
}

TEST(Ros2Msgs, EveryIdlStructIsAMsgFileWithTheSameFieldsInTheSameOrder) {
  const auto idl = parse_idl(read(kRoot / "idl/cooptraj_msgs.idl"));
  const auto msgs = msg_files();
  ASSERT_GE(idl.size(), 11u);
  EXPECT_EQ(idl.size(), msgs.size());
  for (const auto& [name, fields] : idl) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(msgs.count(name)) << "no msg/" << name << ".msg";
    EXPECT_EQ(msgs.at(name), fields);
  }
  // package.xml and CMakeLists.txt name the package and every message.
  const std::string cmake = read(kMsgDir.parent_path() / "CMakeLists.txt");
  EXPECT_NE(read(kMsgDir.parent_path() / "package.xml").find("<name>cooptraj_msgs</name>"), std::string::npos);
  for (const auto& [name, fields] : msgs) EXPECT_NE(cmake.find("msg/" + name + ".msg"), std::string::npos) << name;
}

/// CDR (XCDR1, little endian) walked by a .msg description: reads every field
/// into a flat list of raw values and writes them back.
class CdrWalker {
 public:
  CdrWalker(const std::map<std::string, Message>& msgs, const std::vector<std::uint8_t>& bytes)
      : msgs_(msgs), in_(bytes) {}

  /// Reads a message of type `type`; false when the bytes run out.
  bool read(const std::string& type) {
    for (const Field& f : msgs_.at(type)) {
      if (f.array == 0) {
        if (!read_one(f.type)) return false;
      } else {
        std::uint32_t n = static_cast<std::uint32_t>(f.array);
        if (f.array < 0) {
          if (!primitive(4)) return false;
          std::memcpy(&n, values_.back().data(), 4);
        }
        for (std::uint32_t i = 0; i < n; ++i) {
          if (!read_one(f.type)) return false;
        }
      }
    }
    return true;
  }
  [[nodiscard]] std::size_t position() const { return pos_; }
  /// The values read, written again with their alignment (offsets from the encapsulation header on).
  [[nodiscard]] std::vector<std::uint8_t> rewrite() const {
    std::vector<std::uint8_t> out(in_.begin(), in_.begin() + 4);  // encapsulation header
    for (std::size_t i = 0; i < values_.size(); ++i) {
      while ((out.size() - 4) % align_[i] != 0) out.push_back(0);
      out.insert(out.end(), values_[i].begin(), values_[i].end());
    }
    return out;
  }
  /// The string values read, in order.
  std::vector<std::string> strings;
  /// The float64 values read, in order.
  std::vector<double> doubles;

 private:
  static std::size_t size_of(const std::string& t) {
    static const std::map<std::string, std::size_t> kSizes = {
        {"bool", 1},  {"uint8", 1},  {"int8", 1},   {"byte", 1},    {"char", 1},    {"int16", 2},  {"uint16", 2},
        {"int32", 4}, {"uint32", 4}, {"float32", 4}, {"int64", 8},  {"uint64", 8},  {"float64", 8}};
    const auto it = kSizes.find(t);
    return it == kSizes.end() ? 0 : it->second;
  }
  bool primitive(std::size_t size) {
    while ((pos_ - 4) % size != 0) ++pos_;  // alignment counts from after the encapsulation header
    if (pos_ + size > in_.size()) return false;
    values_.emplace_back(in_.begin() + static_cast<std::ptrdiff_t>(pos_),
                         in_.begin() + static_cast<std::ptrdiff_t>(pos_ + size));
    align_.push_back(size);
    pos_ += size;
    return true;
  }
  bool read_one(const std::string& t) {
    if (t == "string") {
      if (!primitive(4)) return false;
      std::uint32_t n = 0;
      std::memcpy(&n, values_.back().data(), 4);
      if (n == 0 || pos_ + n > in_.size() || in_[pos_ + n - 1] != 0) return false;  // length counts the NUL
      strings.emplace_back(in_.begin() + static_cast<std::ptrdiff_t>(pos_),
                           in_.begin() + static_cast<std::ptrdiff_t>(pos_ + n - 1));
      values_.emplace_back(in_.begin() + static_cast<std::ptrdiff_t>(pos_),
                           in_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
      align_.push_back(1);
      pos_ += n;
      return true;
    }
    if (const std::size_t size = size_of(t)) {
      if (!primitive(size)) return false;
      if (t == "float64") {
        double v = 0;
        std::memcpy(&v, values_.back().data(), 8);
        doubles.push_back(v);
      }
      return true;
    }
    return read(t);  // a nested message
  }

  const std::map<std::string, Message>& msgs_;
  const std::vector<std::uint8_t>& in_;
  std::size_t pos_ = 4;
  std::vector<std::vector<std::uint8_t>> values_;
  std::vector<std::size_t> align_;
};

template <typename T>
void expect_cdr_round_trip(const std::string& type, const T& sample, const std::string& first_string,
                           double first_double) {
  SCOPED_TRACE(type);
  const auto msgs = msg_files();
  const Result<std::vector<std::uint8_t>> cdr = dds::encode_cdr(sample);
  ASSERT_TRUE(cdr.is_ok());
  const std::vector<std::uint8_t>& bytes = *cdr;
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01) << "CDR_LE, as ROS 2 writes it";
  CdrWalker walker(msgs, bytes);
  ASSERT_TRUE(walker.read(type)) << "the .msg description asks for more bytes than the IDL type wrote";
  // Only alignment padding (< 8 bytes, zero) may follow the last field.
  ASSERT_LE(bytes.size() - walker.position(), 7u);
  for (std::size_t i = walker.position(); i < bytes.size(); ++i) EXPECT_EQ(bytes[i], 0) << "byte " << i;
  std::vector<std::uint8_t> again = walker.rewrite();
  again.resize(bytes.size(), 0);
  EXPECT_EQ(again, bytes);
  // The fields land where the .msg says: the header's agent id first, then the first float64.
  ASSERT_FALSE(walker.strings.empty());
  EXPECT_EQ(walker.strings.front(), first_string);
  if (!std::isnan(first_double)) {
    ASSERT_FALSE(walker.doubles.empty());
    EXPECT_DOUBLE_EQ(walker.doubles.front(), first_double);
  }
}

TEST(Ros2Msgs, TheIdlTypesCdrReadsAndWritesBackByTheMsgDescriptions) {
  const DetectionArray d = testing::sample_detection_array(7);
  expect_cdr_round_trip("DetectionArray", d, d.header.agent_id, d.sensor_pose.x);
  const EgoState e = testing::sample_ego_state(8);
  expect_cdr_round_trip("EgoState", e, e.header.agent_id, e.latitude_deg);
  const VehicleState v = testing::sample_vehicle_state(9);
  expect_cdr_round_trip("VehicleState", v, v.header.agent_id, v.speed_mps);
  const TrackArray t = testing::sample_track_array(10);
  ASSERT_FALSE(t.tracks.empty());
  expect_cdr_round_trip("TrackArray", t, t.header.agent_id, t.tracks.front().x);
  const AgentStatus a = testing::sample_agent_status(11);
  expect_cdr_round_trip("AgentStatus", a, a.header.agent_id, std::numeric_limits<double>::quiet_NaN());
  const CompressedImage c = testing::sample_compressed_image(12, 333);
  expect_cdr_round_trip("CompressedImage", c, c.header.agent_id, std::numeric_limits<double>::quiet_NaN());
}

TEST(Ros2Msgs, BagTypeNamesAreThePackagesMessages) {
  for (const dds::MessageType t : {dds::MessageType::kDetectionArray, dds::MessageType::kEgoState,
                                   dds::MessageType::kVehicleState, dds::MessageType::kTrackArray,
                                   dds::MessageType::kAgentStatus, dds::MessageType::kCompressedImage}) {
    const std::string name = dds::ros_type_name(t);
    ASSERT_EQ(name.rfind("cooptraj_msgs/msg/", 0), 0u) << name;
    EXPECT_TRUE(fs::exists(kMsgDir / (name.substr(std::string("cooptraj_msgs/msg/").size()) + ".msg"))) << name;
  }
}

}  // namespace
}  // namespace cooptraj
