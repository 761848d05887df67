#pragma once
/// @file bag_layout.hpp
/// The record layout of a ROS 1 bag (format 2.0), read without rosbag_storage,
/// and the checks that keep rosbag_storage inside its buffers.
///
/// rosbag_storage trusts every length and position in a bag: it sizes a
/// buffer by a record's claimed length before reading it, seeks to the
/// positions the file header and chunk infos name, parses a header field of
/// any claimed length, and reads a message at whatever offset in its
/// decompressed chunk an index entry names. A few damaged bytes make it
/// allocate gigabytes or read outside its buffers. BagLayout checks the
/// top-level records when the bag is opened (cheap: the headers and the index
/// records only), and a chunk's records the first time a message from it is
/// read (that needs the chunk decompressed once more).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cooptraj/common/time.hpp"

namespace cooptraj::ros1::detail {

class BagLayout {
 public:
  /// Chunks whose records claim more bytes than this are refused as damaged
  /// (rosbag_storage would allocate the claim; recorders write chunks of about
  /// 768 KiB, or one message when it is larger).
  static constexpr std::uint32_t kMaxChunkBytes = 512U << 20U;

  /// Walks the top-level records of `path`: "" when they fit in the file (or
  /// it is no v2.0 bag: rosbag_storage says what is wrong then), otherwise why
  /// not. The version line is read as rosbag_storage reads it (sscanf
  /// "#ROS%s V%d.%d" into a 100-byte buffer).
  [[nodiscard]] std::string read(const std::filesystem::path& path);

  /// "" when every index entry of `topic` at record time `time_ns` names the
  /// start of a message record inside a sound chunk (one whose records fit in
  /// its decompressed bytes, up to that message), otherwise why not. Entries
  /// are matched by topic and time, which rosbag_storage's MessageInstance
  /// exposes: a superset of the one entry it will read.
  [[nodiscard]] std::string message_problem(const std::string& topic, TimestampNs time_ns);

 private:
  struct Chunk {
    std::uint64_t data_pos = 0;     ///< file position of the chunk's (compressed) bytes
    std::uint32_t data_length = 0;  ///< their length
    std::uint32_t size = 0;         ///< the header's uncompressed size
    std::string compression;
  };
  struct Entry {
    std::uint32_t connection = 0;
    TimestampNs time_ns = 0;
    std::uint64_t chunk_pos = 0;  ///< the chunk record's file position
    std::uint32_t offset = 0;     ///< into the decompressed chunk
    bool operator<(const Entry& o) const {
      return connection != o.connection ? connection < o.connection : time_ns < o.time_ns;
    }
  };
  struct ChunkCheck {
    std::vector<std::uint32_t> messages;  ///< offsets of the message records found, ascending
    std::string problem;                  ///< why the walk stopped before the end; "" when it did not
  };

  const ChunkCheck& check_chunk(std::uint64_t chunk_pos);

  std::filesystem::path path_;
  std::map<std::string, std::vector<std::uint32_t>> connections_;  ///< topic -> connection ids
  std::map<std::uint64_t, Chunk> chunks_;                          ///< by record position
  std::vector<Entry> entries_;                                     ///< sorted
  std::map<std::uint64_t, ChunkCheck> checked_;                    ///< by chunk position
};

}  // namespace cooptraj::ros1::detail
