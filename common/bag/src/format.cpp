#include "cooptraj/bag/format.hpp"

#include <yaml-cpp/yaml.h>

#include <cinttypes>
#include <cstdio>
#include <ctime>
#include <sstream>

#include "cooptraj/common/saturating.hpp"

namespace cooptraj::bag {

std::string ros_topic_name(std::string_view dds_topic) {
  if (!dds_topic.empty() && dds_topic.front() == '/') return std::string(dds_topic);
  return "/" + std::string(dds_topic);
}

std::string dds_topic_name(std::string_view bag_topic) {
  if (!bag_topic.empty() && bag_topic.front() == '/') bag_topic.remove_prefix(1);
  return std::string(bag_topic);
}

namespace {

/// rosbag2 writes "infinite" durations as the largest rmw_time_t it can hold.
constexpr const char* kInfiniteSec = "9223372036";
constexpr const char* kInfiniteNsec = "854775807";

/// A YAML double-quoted scalar (the offered_qos_profiles text has newlines).
std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default: out += c;
    }
  }
  out += '"';
  return out;
}

std::string duration_yaml(DurationNs ns, const char* indent) {
  if (ns <= 0) {
    return std::string(indent) + "sec: " + kInfiniteSec + "\n" + indent + "nsec: " + kInfiniteNsec + "\n";
  }
  return std::string(indent) + "sec: " + std::to_string(ns / kNsPerSecond) + "\n" + indent +
         "nsec: " + std::to_string(ns % kNsPerSecond) + "\n";
}

Status missing(const std::string& key) {
  return {StatusCode::kInvalidArgument, "metadata.yaml: missing or malformed key '" + key + "'"};
}

template <typename T>
bool read_scalar(const YAML::Node& node, const char* key, T& out) {
  const YAML::Node value = node[key];
  if (!value || !value.IsScalar()) return false;
  try {
    out = value.as<T>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

bool read_nested(const YAML::Node& node, const char* key, const char* inner, std::int64_t& out) {
  const YAML::Node value = node[key];
  return value && value.IsMap() && read_scalar(value, inner, out);
}

}  // namespace

const std::vector<std::string>& schema_statements() {
  static const std::vector<std::string> kStatements = {
      "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);",
      "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);",
      "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
      "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);",
      "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL,"
      "data BLOB NOT NULL);",
      "CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
      // CoopTraj side tables: the writer's source time and identity of each message.
      "CREATE TABLE cooptraj_writers(id INTEGER PRIMARY KEY,guid TEXT NOT NULL);",
      "CREATE TABLE cooptraj_message_info(message_id INTEGER PRIMARY KEY,source_timestamp INTEGER NOT NULL,"
      "writer_id INTEGER NOT NULL);",
      "INSERT INTO schema(schema_version,ros_distro) VALUES(" + std::to_string(kSchemaVersion) + ",'" +
          kRosDistro + "');",
  };
  return kStatements;
}

std::string offered_qos_profiles_yaml(const OfferedQos& qos) {
  // rmw enum values: history 1 keep_last, 2 keep_all; reliability 1 reliable, 2 best_effort;
  // durability 1 transient_local, 2 volatile; liveliness 1 automatic.
  std::string out;
  out += std::string("- history: ") + (qos.keep_all ? "2" : "1") + "\n";
  out += "  depth: " + std::to_string(qos.keep_all ? 0 : qos.history_depth) + "\n";
  out += std::string("  reliability: ") + (qos.reliable ? "1" : "2") + "\n";
  out += std::string("  durability: ") + (qos.transient_local ? "1" : "2") + "\n";
  out += "  deadline:\n" + duration_yaml(0, "    ");
  out += "  lifespan:\n" + duration_yaml(0, "    ");
  out += "  liveliness: 1\n";
  out += "  liveliness_lease_duration:\n" + duration_yaml(qos.liveliness_lease_ns, "    ");
  out += "  avoid_ros_namespace_conventions: false";
  return out;
}

std::string to_metadata_yaml(const BagMetadata& m) {
  std::ostringstream out;
  out << "rosbag2_bagfile_information:\n";
  out << "  version: " << m.version << "\n";
  out << "  storage_identifier: " << m.storage_identifier << "\n";
  out << "  duration:\n    nanoseconds: " << m.duration_ns << "\n";
  out << "  starting_time:\n    nanoseconds_since_epoch: " << m.starting_time_ns << "\n";
  out << "  message_count: " << m.message_count << "\n";
  out << "  topics_with_message_count:";
  if (m.topics_with_message_count.empty()) out << " []";
  out << "\n";
  for (const TopicCount& t : m.topics_with_message_count) {
    out << "    - topic_metadata:\n";
    out << "        name: " << quoted(t.topic.name) << "\n";
    out << "        type: " << t.topic.type << "\n";
    out << "        serialization_format: " << t.topic.serialization_format << "\n";
    out << "        offered_qos_profiles: " << quoted(t.topic.offered_qos_profiles) << "\n";
    out << "      message_count: " << t.message_count << "\n";
  }
  out << "  compression_format: " << quoted(m.compression_format) << "\n";
  out << "  compression_mode: " << quoted(m.compression_mode) << "\n";
  out << "  relative_file_paths:";
  if (m.relative_file_paths.empty()) out << " []";
  out << "\n";
  for (const std::string& p : m.relative_file_paths) out << "    - " << quoted(p) << "\n";
  out << "  files:";
  if (m.files.empty()) out << " []";
  out << "\n";
  for (const FileInfo& f : m.files) {
    out << "    - path: " << quoted(f.path) << "\n";
    out << "      starting_time:\n        nanoseconds_since_epoch: " << f.starting_time_ns << "\n";
    out << "      duration:\n        nanoseconds: " << f.duration_ns << "\n";
    out << "      message_count: " << f.message_count << "\n";
  }
  return out.str();
}

Result<BagMetadata> parse_metadata_yaml(std::string_view text) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return Status{StatusCode::kInvalidArgument, std::string("metadata.yaml: not YAML: ") + e.what()};
  }
  if (!root.IsMap() || !root["rosbag2_bagfile_information"] || !root["rosbag2_bagfile_information"].IsMap()) {
    return missing("rosbag2_bagfile_information");
  }
  const YAML::Node info = root["rosbag2_bagfile_information"];
  BagMetadata m;
  if (!read_scalar(info, "version", m.version)) return missing("version");
  if (!read_scalar(info, "storage_identifier", m.storage_identifier)) return missing("storage_identifier");
  if (!read_nested(info, "duration", "nanoseconds", m.duration_ns)) return missing("duration.nanoseconds");
  if (!read_nested(info, "starting_time", "nanoseconds_since_epoch", m.starting_time_ns)) {
    return missing("starting_time.nanoseconds_since_epoch");
  }
  if (!read_scalar(info, "message_count", m.message_count)) return missing("message_count");
  const YAML::Node topics = info["topics_with_message_count"];
  if (!topics || !topics.IsSequence()) return missing("topics_with_message_count");
  for (const YAML::Node& entry : topics) {
    TopicCount t;
    const YAML::Node meta = entry["topic_metadata"];
    if (!meta || !meta.IsMap() || !read_scalar(meta, "name", t.topic.name) || !read_scalar(meta, "type", t.topic.type) ||
        !read_scalar(meta, "serialization_format", t.topic.serialization_format)) {
      return missing("topics_with_message_count[].topic_metadata");
    }
    read_scalar(meta, "offered_qos_profiles", t.topic.offered_qos_profiles);
    if (!read_scalar(entry, "message_count", t.message_count)) return missing("topics_with_message_count[].message_count");
    m.topics_with_message_count.push_back(std::move(t));
  }
  read_scalar(info, "compression_format", m.compression_format);
  read_scalar(info, "compression_mode", m.compression_mode);
  const YAML::Node paths = info["relative_file_paths"];
  if (!paths || !paths.IsSequence()) return missing("relative_file_paths");
  for (const YAML::Node& p : paths) {
    if (!p.IsScalar()) return missing("relative_file_paths[]");
    m.relative_file_paths.push_back(p.as<std::string>());
  }
  if (const YAML::Node files = info["files"]; files) {  // version >= 5
    if (!files.IsSequence()) return missing("files");
    for (const YAML::Node& f : files) {
      FileInfo fi;
      if (!read_scalar(f, "path", fi.path) ||
          !read_nested(f, "starting_time", "nanoseconds_since_epoch", fi.starting_time_ns) ||
          !read_nested(f, "duration", "nanoseconds", fi.duration_ns) ||
          !read_scalar(f, "message_count", fi.message_count)) {
        return missing("files[]");
      }
      m.files.push_back(std::move(fi));
    }
  }
  return m;
}

std::vector<std::string> compare_metadata(const BagMetadata& claimed, const BagMetadata& actual) {
  std::vector<std::string> out;
  if (claimed.message_count != actual.message_count) {
    out.push_back("message_count: metadata.yaml says " + std::to_string(claimed.message_count) +
                  ", the database holds " + std::to_string(actual.message_count));
  }
  for (const TopicCount& a : actual.topics_with_message_count) {
    const TopicCount* c = nullptr;
    for (const TopicCount& t : claimed.topics_with_message_count) {
      if (t.topic.name == a.topic.name) c = &t;
    }
    if (c == nullptr) {
      out.push_back("topic " + a.topic.name + ": missing from metadata.yaml");
    } else if (c->message_count != a.message_count) {
      out.push_back("topic " + a.topic.name + ": metadata.yaml says " + std::to_string(c->message_count) +
                    " messages, the database holds " + std::to_string(a.message_count));
    } else if (c->topic.type != a.topic.type) {
      out.push_back("topic " + a.topic.name + ": metadata.yaml says type " + c->topic.type + ", the database " +
                    a.topic.type);
    }
  }
  for (const TopicCount& c : claimed.topics_with_message_count) {
    bool found = false;
    for (const TopicCount& a : actual.topics_with_message_count) found = found || a.topic.name == c.topic.name;
    if (!found) out.push_back("topic " + c.topic.name + ": in metadata.yaml but not in the database");
  }
  if (claimed.relative_file_paths != actual.relative_file_paths) {
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& p : v) s += (s.empty() ? "" : ",") + p;
      return "[" + s + "]";
    };
    out.push_back("relative_file_paths: metadata.yaml says " + join(claimed.relative_file_paths) + ", found " +
                  join(actual.relative_file_paths));
  }
  if (claimed.message_count == actual.message_count && actual.message_count > 0 &&
      (claimed.starting_time_ns != actual.starting_time_ns || claimed.duration_ns != actual.duration_ns)) {
    out.push_back("time range: metadata.yaml disagrees with the database");
  }
  return out;
}

bool should_split(const SplitPolicy& policy, std::uint64_t file_size_bytes, std::uint64_t file_message_count,
                  TimestampNs file_start_ns, TimestampNs stamp_ns) noexcept {
  if (file_message_count == 0) return false;
  if (policy.max_bag_size_bytes > 0 && file_size_bytes >= policy.max_bag_size_bytes) return true;
  return policy.max_bag_duration_ns > 0 && saturating_sub(stamp_ns, file_start_ns) >= policy.max_bag_duration_ns;
}

std::string storage_file_name(std::string_view bag_name, std::size_t index) {
  return std::string(bag_name) + "_" + std::to_string(index) + ".db3";
}

double TopicSummary::rate_hz() const noexcept {
  if (message_count < 2 || last_ns <= first_ns) return 0.0;
  return static_cast<double>(message_count - 1) / to_seconds(last_ns - first_ns);
}

std::string format_utc(TimestampNs stamp_ns) {
  const std::time_t seconds = static_cast<std::time_t>(stamp_ns / kNsPerSecond);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M:%S", &tm);
  char out[64];
  std::snprintf(out, sizeof(out), "%s.%09" PRId64 " UTC", date, stamp_ns % kNsPerSecond);
  return out;
}

std::string format_summary(const BagSummary& s) {
  std::ostringstream out;
  char line[512];
  out << "Bag:               " << s.path << "\n";
  out << "Files:             ";
  for (std::size_t i = 0; i < s.files.size(); ++i) out << (i == 0 ? "" : ", ") << s.files[i];
  out << "\n";
  std::snprintf(line, sizeof(line), "Size:              %.3f MiB\n", static_cast<double>(s.size_bytes) / 1048576.0);
  out << line;
  out << "Storage id:        " << kStorageIdentifier << "\n";
  const DurationNs duration = s.message_count > 0 ? s.end_ns - s.start_ns : 0;
  std::snprintf(line, sizeof(line), "Duration:          %.3f s\n", to_seconds(duration));
  out << line;
  if (s.message_count > 0) {
    out << "Start:             " << format_utc(s.start_ns) << " (" << s.start_ns << " ns)\n";
    out << "End:               " << format_utc(s.end_ns) << " (" << s.end_ns << " ns)\n";
  }
  out << "Messages:          " << s.message_count << "\n";
  out << "Topics:            " << s.topics.size() << "\n";
  for (const TopicSummary& t : s.topics) {
    std::snprintf(line, sizeof(line), "  %-28s %-38s count %-8llu rate %8.2f Hz  %.3f .. %.3f s\n", t.name.c_str(),
                  t.type.c_str(), static_cast<unsigned long long>(t.message_count), t.rate_hz(),
                  t.message_count > 0 ? to_seconds(t.first_ns - s.start_ns) : 0.0,
                  t.message_count > 0 ? to_seconds(t.last_ns - s.start_ns) : 0.0);
    out << line;
  }
  for (const std::string& p : s.problems) out << "Problem:           " << p << "\n";
  return out.str();
}

}  // namespace cooptraj::bag
