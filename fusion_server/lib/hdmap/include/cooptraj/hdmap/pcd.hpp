#pragma once
/// @file pcd.hpp
/// Point-cloud maps as PCD v0.7 files (the format Autoware and PCL load):
/// fields x y z intensity, float32 each, DATA binary (little-endian, as PCL
/// writes on x86 and ARM). Streams only: the caller opens the file.

#include <cstdint>
#include <istream>
#include <ostream>
#include <span>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/hdmap/tile_map.hpp"

namespace cooptraj::hdmap {

/// The header of a binary x y z intensity PCD with `points` points (ends with "DATA binary\n").
[[nodiscard]] std::string pcd_header(std::uint64_t points);

/// Writes a whole PCD (header and points). A failed stream gives kIoError.
[[nodiscard]] Status write_pcd(std::ostream& out, std::span<const MapPoint> points);

/// Appends the binary records of `points` (16 bytes each) after a header written before.
[[nodiscard]] Status write_pcd_points(std::ostream& out, std::span<const MapPoint> points);

/// Reads a PCD with float fields x y z and intensity (any order, other float fields skipped), DATA binary
/// or ascii. kInvalidArgument for another layout, kTruncated when the data ends early.
[[nodiscard]] Result<std::vector<MapPoint>> read_pcd(std::istream& in);

}  // namespace cooptraj::hdmap
