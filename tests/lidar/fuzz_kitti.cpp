// libFuzzer harness: arbitrary bytes as a KITTI velodyne .bin. Every 16-byte
// record is one point with x/y/z as stored; any other size is kTruncated.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <span>

#include "cooptraj/lidar/kitti.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_kitti invariant broken: %s\n", what);
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::lidar;
  const std::span<const std::uint8_t> bytes(data, size);
  auto cloud = parse_kitti_bin(bytes);
  if (size % 16 != 0) {
    if (cloud || cloud.status().code() != cooptraj::StatusCode::kTruncated) fail("a partial record was accepted");
    return 0;
  }
  if (!cloud) fail("a whole number of records was refused");
  if (cloud.value().points.size() != size / 16) fail("point count is not size / 16");
  for (std::size_t i = 0; i < cloud.value().points.size(); ++i) {
    const LidarPoint& p = cloud.value().points[i];
    float v[4];
    std::memcpy(v, data + 16 * i, 16);
    if (std::memcmp(&p.x_m, &v[0], 4) != 0 || std::memcmp(&p.y_m, &v[1], 4) != 0 || std::memcmp(&p.z_m, &v[2], 4) != 0) {
      fail("x/y/z differ from the record");
    }
    if (std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(p.distance_m) &&
        p.distance_m < 0) {
      fail("negative distance");
    }
  }
  // Encoding the cloud again gives a file of the same size whose x/y/z are the input's.
  const auto encoded = encode_kitti_bin(cloud.value());
  if (encoded.size() != size) fail("re-encoded size differs");
  for (std::size_t i = 0; i < size; i += 16) {
    if (std::memcmp(encoded.data() + i, data + i, 12) != 0) fail("re-encoded x/y/z differ");
  }
  return 0;
}
