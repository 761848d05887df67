#pragma once
/// @file pcd.hpp
/// PCD (Point Cloud Library format, v0.7) writing and reading on streams.
///
/// Written fields: x y z intensity (float32), ring (uint16), time (float32,
/// seconds since the cloud's stamp). The cloud stamp is kept in a comment line
/// `# stamp_ns <int64>`. Reading accepts any field layout with at least
/// x y z (F4/F8/I/U of any size, COUNT 1; other fields are skipped), DATA
/// ascii, binary and binary_compressed (LZF).

#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar {

enum class PcdEncoding : std::uint8_t { kAscii, kBinary };

/// Writes `cloud` as PCD. Returns kIoError when the stream fails.
Status write_pcd(std::ostream& out, const PointCloud& cloud, PcdEncoding encoding);

/// What read_pcd passed over.
struct PcdReadStats {
  static constexpr std::size_t kMaxProblems = 20;
  struct Problem {
    std::size_t line = 0;  ///< 1-based line of the file
    std::string what;
  };
  std::size_t skipped_lines = 0;  ///< ascii data lines with the wrong value count or a non-number, not read
  std::vector<Problem> problems;  ///< the first kMaxProblems of them
};

/// Reads a PCD (a leading UTF-8 byte-order mark is ignored). kInvalidArgument on a malformed
/// header, on binary bytes under `DATA ascii`, on text (or the wrong size) under `DATA binary`;
/// kTruncated when the data ends early. Ascii data is read a line per point: a line with the
/// wrong number of values or a value that is no number is skipped and counted in `stats`, the
/// other points kept. Points with non-finite x/y/z are kept as read.
Result<PointCloud> read_pcd(std::istream& in, PcdReadStats* stats = nullptr);

}  // namespace cooptraj::lidar
