#include "bag_layout.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string_view>
#include <utility>

namespace cooptraj::ros1::detail {
namespace {

// Record ops of format 2.0.
constexpr char kOpMessageData = 0x02;
constexpr char kOpFileHeader = 0x03;
constexpr char kOpIndexData = 0x04;
constexpr char kOpChunk = 0x05;
constexpr char kOpChunkInfo = 0x06;
constexpr char kOpConnection = 0x07;

using Fields = std::vector<std::pair<std::string_view, std::string_view>>;

/// Splits `bytes` into its fields (u32 length, name=value): "" or why they do
/// not lie inside it. ros::Header::parse reads a field of any claimed length.
std::string split_fields(std::string_view bytes, Fields& fields, const std::string& what) {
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
}

std::string_view field(const Fields& fields, std::string_view name) {
  for (const auto& [n, v] : fields) {
    if (n == name) return v;
  }
  return {};
}

char op_of(const Fields& fields) {
  const std::string_view op = field(fields, "op");
  return op.size() == 1 ? op[0] : '\0';
}

template <typename T>
bool scalar(const Fields& fields, std::string_view name, T& out) {
  const std::string_view v = field(fields, name);
  if (v.size() != sizeof(T)) return false;
  std::memcpy(&out, v.data(), sizeof(T));
  return true;
}

std::uint32_t u32_at(const char* p) {
  std::uint32_t v = 0;
  std::memcpy(&v, p, 4);
  return v;
}

}  // namespace

std::string BagLayout::read(const std::filesystem::path& path) {
  path_ = path;
  std::ifstream in(path, std::ios::binary);
  // rosbag_storage reads the version line with fgets into 1024 bytes and reads on at its strlen:
  // up to and including the first newline, at most 1023 bytes, cut at a NUL (found by
  // fuzz_ros1_bag: a line without a newline ran on past 1023 bytes here, so the record checks
  // started elsewhere than rosbag_storage, which took four spaces for a 539 MB header length).
  std::string line(1023, '\0');
  in.read(line.data(), static_cast<std::streamsize>(line.size()));
  line.resize(static_cast<std::size_t>(in.gcount()));
  if (const std::size_t newline = line.find('\n'); newline != std::string::npos) line.resize(newline + 1);
  if (const std::size_t nul = line.find('\0'); nul != std::string::npos) line.resize(nul);
  if (line.rfind("#ROS", 0) != 0) return "";
  const std::size_t word = line.find_first_of(" \t\n\v\f\r", 4);
  if ((word == std::string::npos ? line.size() : word) - 4 >= 100) {
    return "the version line's word is longer than rosbag_storage's 100-byte buffer";
  }
  char kind[100] = {};
  int major = 0, minor = 0;
  if (std::sscanf(line.c_str(), "#ROS%99s V%d.%d", kind, &major, &minor) != 3) return "";
  // rosbag_storage computes major * 100 + minor in int, which wraps for huge numbers (found by
  // fuzz_ros1_bag): the same value, computed without the overflow.
  const auto bag_version =
      static_cast<std::int32_t>(static_cast<std::uint32_t>(major) * 100U + static_cast<std::uint32_t>(minor));
  if (bag_version != 200) return "";  // not what rosbag_storage reads as version 200
  in.clear();
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  std::uint64_t at = std::min<std::uint64_t>(line.size(), size);
  std::vector<std::uint64_t> starts;                         // of every record, ascending
  std::vector<std::pair<std::uint64_t, std::string>> seeks;  // positions rosbag_storage seeks to, and what names them
  std::vector<std::uint64_t> chunk_starts;                   // the records chunk infos must name
  std::string header;
  std::string data;
  Fields fields;
  Fields inner;
  std::uint64_t last_chunk = 0;
  bool after_chunk = false;
  while (at < size) {
    const std::uint64_t record = at;
    starts.push_back(record);
    const std::string where = " at byte " + std::to_string(record);
    char op = 0;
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
        if (!in.read(header.data(), static_cast<std::streamsize>(length)))
          return "record header" + where + " is cut off";
        if (std::string p = split_fields(header, fields, "record header" + where); !p.empty()) return p;
        op = op_of(fields);
        // File header: index_pos; chunk info: chunk_pos (u64 each).
        std::uint64_t pos = 0;
        if (op == kOpFileHeader && scalar(fields, "index_pos", pos) && pos != 0) {
          seeks.emplace_back(pos, "index_pos of the record" + where);
        }
        // (index_pos 0 is an unindexed bag, which rosbag_storage refuses; chunk_pos 0 it seeks to:
        // found by fuzz_ros1_bag, it read the version line as a 1.4 GB chunk header.)
        if (op == kOpChunkInfo && scalar(fields, "chunk_pos", pos)) {
          seeks.emplace_back(pos, "chunk_pos of the record" + where);
          chunk_starts.push_back(pos);
        }
        at += length;
        continue;
      }
      // The data part, `length` bytes from `at`.
      if (op == kOpConnection || op == kOpIndexData) {
        data.assign(length, '\0');
        if (!in.read(data.data(), static_cast<std::streamsize>(length))) return "record data" + where + " is cut off";
      }
      if (op == kOpConnection) {  // its data is a header too
        if (std::string p = split_fields(data, inner, "connection header" + where); !p.empty()) return p;
        std::uint32_t connection = 0;
        if (scalar(fields, "conn", connection)) connections_[std::string(field(fields, "topic"))].push_back(connection);
      } else if (op == kOpChunk) {
        Chunk chunk;
        chunk.data_pos = at;
        chunk.data_length = length;
        chunk.compression = std::string(field(fields, "compression"));
        if (!scalar(fields, "size", chunk.size)) chunk.size = length;
        chunks_[record] = std::move(chunk);
        last_chunk = record;
        after_chunk = true;
      } else if (op == kOpIndexData) {
        // rosbag_storage reads the index records that follow a chunk as that chunk's (entries of
        // u32 sec, u32 nsec, u32 offset), `count` of them whatever the data length says.
        std::uint32_t version = 0, connection = 0, count = 0;
        if (after_chunk && scalar(fields, "ver", version) && version == 1 && scalar(fields, "conn", connection) &&
            scalar(fields, "count", count)) {
          if (static_cast<std::uint64_t>(count) * 12U != length) {
            return "index record" + where + " claims " + std::to_string(count) + " entries in " +
                   std::to_string(length) + " bytes";
          }
          for (std::uint32_t i = 0; i < count; ++i) {
            const char* e = data.data() + static_cast<std::size_t>(i) * 12U;
            const TimestampNs time_ns =
                static_cast<TimestampNs>(u32_at(e)) * 1'000'000'000LL + static_cast<TimestampNs>(u32_at(e + 4));
            entries_.push_back(Entry{connection, time_ns, last_chunk, u32_at(e + 8)});
          }
        }
      } else {
        after_chunk = false;
      }
      at += length;
    }
  }
  for (const auto& [pos, what] : seeks) {
    if (!std::binary_search(starts.begin(), starts.end(), pos)) {
      return what + " (" + std::to_string(pos) + ") is not the start of a record";
    }
  }
  for (const std::uint64_t pos : chunk_starts) {
    if (chunks_.count(pos) == 0) return "chunk_pos " + std::to_string(pos) + " of a chunk info is not a chunk record";
  }
  std::stable_sort(entries_.begin(), entries_.end());
  return "";
}

const BagLayout::ChunkCheck& BagLayout::check_chunk(std::uint64_t chunk_pos) {
  if (const auto done = checked_.find(chunk_pos); done != checked_.end()) return done->second;
  ChunkCheck& check = checked_[chunk_pos];
  const Chunk& chunk = chunks_.at(chunk_pos);
  const std::string where = "chunk at byte " + std::to_string(chunk_pos);
  std::string raw(chunk.data_length, '\0');
  std::ifstream in(path_, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(chunk.data_pos));
  if (!in.read(raw.data(), static_cast<std::streamsize>(raw.size()))) {
    check.problem = where + " cannot be read";
    return check;
  }
  // The bytes rosbag_storage's buffer will hold: the data itself, uncompressed (its buffer is the
  // data's length then), or `size` bytes, all of which the decompressor must fill (rosbag_storage
  // accepts a short stream and reads the rest of its buffer uninitialised).
  std::string bytes;
  if (chunk.compression == "none") {
    bytes = std::move(raw);
  } else if (chunk.compression == "bz2" || chunk.compression == "lz4") {
    if (chunk.size > kMaxChunkBytes) {
      check.problem = where + " claims " + std::to_string(chunk.size) + " uncompressed bytes, more than " +
                      std::to_string(kMaxChunkBytes) + " (damaged)";
      return check;
    }
    std::unique_ptr<char[]> out(new char[chunk.size + 1U]);  // one more: a longer stream shows
    unsigned int produced = chunk.size + 1U;
    const int rc =
        chunk.compression == "bz2"
            ? BZ2_bzBuffToBuffDecompress(out.get(), &produced, raw.data(), static_cast<unsigned int>(raw.size()), 0, 0)
            : roslz4_buffToBuffDecompress(raw.data(), static_cast<unsigned int>(raw.size()), out.get(), &produced);
    if ((chunk.compression == "bz2" ? rc != BZ_OK : rc != ROSLZ4_OK) || produced != chunk.size) {
      check.problem = where + ": its " + chunk.compression + " data does not decompress to the " +
                      std::to_string(chunk.size) + " bytes its header claims";
      return check;
    }
    bytes.assign(out.get(), produced);
  } else {
    check.problem = where + " has unknown compression '" + chunk.compression + "'";
    return check;
  }
  // Its records (message data, connections), each of which must lie inside it.
  Fields fields;
  for (std::size_t at = 0; at < bytes.size();) {
    const std::string record = where + ", record at offset " + std::to_string(at);
    if (bytes.size() - at < 4) {
      check.problem = record + " is cut off";
      break;
    }
    const std::uint32_t header_length = u32_at(bytes.data() + at);
    if (header_length > bytes.size() - at - 4 || bytes.size() - at - 4 - header_length < 4) {
      check.problem = record + " has a header past the chunk's end";
      break;
    }
    if (std::string p = split_fields(std::string_view(bytes).substr(at + 4, header_length), fields, record);
        !p.empty()) {
      check.problem = p;
      break;
    }
    const std::size_t data_at = at + 4 + header_length + 4;
    const std::uint32_t data_length = u32_at(bytes.data() + data_at - 4);
    if (data_length > bytes.size() - data_at) {
      check.problem = record + " has data past the chunk's end";
      break;
    }
    if (op_of(fields) == kOpMessageData) check.messages.push_back(static_cast<std::uint32_t>(at));
    at = data_at + data_length;
  }
  return check;
}

std::string BagLayout::message_problem(const std::string& topic, TimestampNs time_ns) {
  const auto connections = connections_.find(topic);
  if (connections == connections_.end()) return "";
  for (const std::uint32_t connection : connections->second) {
    const Entry key{connection, time_ns, 0, 0};
    const auto [first, last] = std::equal_range(entries_.begin(), entries_.end(), key);
    for (auto e = first; e != last; ++e) {
      const ChunkCheck& check = check_chunk(e->chunk_pos);
      if (std::binary_search(check.messages.begin(), check.messages.end(), e->offset)) continue;
      std::string why = "index entry names offset " + std::to_string(e->offset) + " of the chunk at byte " +
                        std::to_string(e->chunk_pos) + ", which is not a message record";
      if (!check.problem.empty()) why += " (" + check.problem + ")";
      return why;
    }
  }
  return "";
}

}  // namespace cooptraj::ros1::detail
