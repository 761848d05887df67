// libFuzzer harness: arbitrary bytes as a point-cloud map PCD through
// hdmap::read_pcd (binary and ascii x y z intensity). A status is the
// documented answer to a broken file; the points read must survive
// write_pcd and read_pcd unchanged, bit for bit.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "cooptraj/hdmap/pcd.hpp"

namespace {
void fail(const char* what) {
  std::fprintf(stderr, "fuzz_map_pcd invariant broken: %s\n", what);
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cooptraj::hdmap;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  const auto points = read_pcd(in);
  if (!points) {
    if (points.status().message().empty()) fail("error without a message");
    return 0;
  }
  std::ostringstream out;
  if (!write_pcd(out, points.value())) fail("writing the points read failed");
  std::istringstream back_in(out.str());
  const auto back = read_pcd(back_in);
  if (!back) fail("the written map does not read back");
  if (back.value().size() != points.value().size()) fail("point count changed in the round trip");
  if (!points.value().empty() &&
      std::memcmp(back.value().data(), points.value().data(), points.value().size() * sizeof(MapPoint)) != 0) {
    fail("points changed in the round trip");
  }
  return 0;
}
