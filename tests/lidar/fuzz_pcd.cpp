// libFuzzer harness: arbitrary bytes as a PCD file through lidar::read_pcd
// (ascii, binary, binary_compressed). A status is the documented answer to a
// broken file; on success the cloud must survive a binary write and read back
// with the same points (x/y/z bit for bit where finite).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <sstream>
#include <string>

#include "cooptraj/lidar/pcd.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_pcd invariant broken: %s\n", what);
  std::abort();
}
bool same(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::lidar;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  auto cloud = read_pcd(in);
  if (!cloud) {
    if (cloud.status().message().empty()) fail("error without a message");
    return 0;
  }
  const PointCloud& c = cloud.value();
  for (const LidarPoint& p : c.points) {
    if (std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.z_m) && !(p.distance_m >= 0)) {
      fail("negative or NaN distance of a finite point");
    }
  }
  if (c.points.size() > 4096) return 0;  // round trip only for small clouds: exec/s
  std::ostringstream out;
  if (!write_pcd(out, c, PcdEncoding::kBinary)) fail("writing the cloud read failed");
  std::istringstream back_in(out.str());
  auto back = read_pcd(back_in);
  if (!back) fail("the written cloud does not read back");
  if (back.value().points.size() != c.points.size()) fail("point count changed in the round trip");
  if (back.value().stamp_ns != c.stamp_ns) fail("stamp changed in the round trip");
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const LidarPoint& a = c.points[i];
    const LidarPoint& b = back.value().points[i];
    if (!same(a.x_m, b.x_m) || !same(a.y_m, b.y_m) || !same(a.z_m, b.z_m)) fail("x/y/z changed in the round trip");
  }
  return 0;
}
