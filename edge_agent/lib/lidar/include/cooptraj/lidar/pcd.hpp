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

#include "cooptraj/common/status.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::lidar {

enum class PcdEncoding : std::uint8_t { kAscii, kBinary };

/// Writes `cloud` as PCD. Returns kIoError when the stream fails.
Status write_pcd(std::ostream& out, const PointCloud& cloud, PcdEncoding encoding);

/// Reads a PCD. kInvalidArgument on a malformed header, kTruncated when the
/// data ends early. Points with non-finite x/y/z are kept as read.
Result<PointCloud> read_pcd(std::istream& in);

}  // namespace cooptraj::lidar
