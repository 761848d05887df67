// Golden test: the real VLP-32C bag decoded with nebula's reference settings
// reproduces nebula's reference cloud; VLP-16 / HDL-32E captures decode to sane geometry.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <iostream>
#include <map>
#include <set>

#include "cooptraj/lidar/pcd.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/lidar_io/cloud_files.hpp"
#include "cooptraj/lidar_io/pcap_packet_source.hpp"
#include "cooptraj/lidar_io/rosbag2_velodyne.hpp"
#include "lidar_test_support.hpp"

namespace cooptraj::lidar {
namespace {

using testing::shared_data;

struct Decoded {
  std::vector<Rotation> rotations;
  DecoderStats decoder;
};

Decoded decode_all(lidar_io::PacketSource& source, VelodyneDecoder& decoder, const AssemblerConfig& ac) {
  RotationAssembler assembler(ac);
  Decoded out;
  std::vector<LidarPoint> pts;
  while (!source.finished()) {
    auto p = source.next();
    if (!p) continue;
    pts.clear();
    (void)decoder.decode(p->bytes, p->stamp_ns, pts);
    assembler.add(pts, out.rotations);
  }
  if (auto r = assembler.flush()) out.rotations.push_back(std::move(*r));
  out.decoder = decoder.stats();
  return out;
}

/// Nearest-neighbour distance from each point of `a` to `b` (grid of 0.1 m cells).
std::vector<double> nearest_distances(const PointCloud& a, const PointCloud& b) {
  constexpr double cell = 0.1;
  auto key = [](double x, double y, double z) {
    auto q = [](double v) { return static_cast<std::int64_t>(std::floor(v / cell)) & 0x1FFFFF; };
    return (q(x) << 42) | (q(y) << 21) | q(z);
  };
  std::multimap<std::int64_t, std::size_t> grid;
  for (std::size_t i = 0; i < b.points.size(); ++i) grid.emplace(key(b.points[i].x_m, b.points[i].y_m, b.points[i].z_m), i);
  std::vector<double> out;
  out.reserve(a.points.size());
  for (const auto& p : a.points) {
    double best = 1e9;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto [lo, hi] = grid.equal_range(key(p.x_m + dx * cell, p.y_m + dy * cell, p.z_m + dz * cell));
          for (auto it = lo; it != hi; ++it) {
            const auto& q = b.points[it->second];
            best = std::min(best, std::hypot(static_cast<double>(p.x_m - q.x_m), static_cast<double>(p.y_m - q.y_m),
                                             static_cast<double>(p.z_m - q.z_m)));
          }
        }
    out.push_back(best);
  }
  return out;
}

class NebulaGolden : public ::testing::Test {
 protected:
  void SetUp() override {
    bag_ = shared_data("lidar/vlp32c_nebula");
    reference_path_ = bag_ / "1713492677464078412_decoded_ground_truth.pcd";
    calibration_ = shared_data("lidar/calibration/VLP32.yaml");
    if (!std::filesystem::exists(reference_path_) || !std::filesystem::exists(calibration_)) {
      GTEST_SKIP() << "shared data missing: lidar/vlp32c_nebula or lidar/calibration/VLP32.yaml";
    }
    reference_ = lidar_io::read_pcd_file(reference_path_);
  }
  // The reference's settings: VLP32.yaml, single strongest, scan_phase 180, 0.4-50 m, 270 -> 90 deg.
  Decoded decode(AzimuthInterpolation interpolation, bool packet_cuts) {
    DecoderConfig dc;
    dc.model = VelodyneModel::kVlp32c;
    dc.return_selection = ReturnSelection::kStrongest;
    dc.azimuth_interpolation = interpolation;
    dc.min_range_m = 0.4;
    dc.max_range_m = 50.0;
    dc.cloud_min_angle_deg = 270.0;
    dc.cloud_max_angle_deg = 90.0;
    VelodyneDecoder decoder(dc, lidar_io::load_calibration_file(calibration_, VelodyneModel::kVlp32c));
    AssemblerConfig ac;
    ac.cut_angle_deg = 180.0;
    ac.cut_on_packet_boundary = packet_cuts;
    lidar_io::Rosbag2PacketSource source(bag_);
    return decode_all(source, decoder, ac);
  }
  std::filesystem::path bag_, reference_path_, calibration_;
  PointCloud reference_;
};

TEST_F(NebulaGolden, ReproducesReferenceCloud) {
  const Decoded d = decode(AzimuthInterpolation::kNebulaCompatible, true);
  EXPECT_EQ(d.decoder.data_packets, 379U);
  ASSERT_GE(d.rotations.size(), 1U);
  const PointCloud& ours = d.rotations.front().cloud;  // the first message's scan
  const double n_ref = static_cast<double>(reference_.points.size());
  const double n = static_cast<double>(ours.points.size());
  std::cout << "[golden] points ours " << ours.points.size() << " reference " << reference_.points.size() << "\n";
  EXPECT_LE(std::fabs(n - n_ref) / n_ref, 0.001);
  ASSERT_EQ(ours.points.size(), reference_.points.size());
  double max_in_order = 0.0;
  for (std::size_t i = 0; i < ours.points.size(); ++i) {
    const auto& a = ours.points[i];
    const auto& b = reference_.points[i];
    max_in_order = std::max(max_in_order, std::hypot(static_cast<double>(a.x_m - b.x_m), static_cast<double>(a.y_m - b.y_m),
                                                     static_cast<double>(a.z_m - b.z_m)));
  }
  const auto nn = nearest_distances(reference_, ours);
  const double max_nn = *std::max_element(nn.begin(), nn.end());
  std::cout << "[golden] max point error in order " << max_in_order << " m, nearest-neighbour " << max_nn << " m\n";
  EXPECT_LT(max_in_order, 0.01);
  EXPECT_LT(max_nn, 0.01);
}

TEST_F(NebulaGolden, FiringTimeInterpolationStaysNearReference) {
  // The default decoder places VLP-32C lasers at their paired firing times (the
  // manual's timing), which differs from nebula's by up to ~0.13 deg at the
  // top channels: a few cm at 50 m. Exact cuts drop the trailing firings past
  // the cut that nebula keeps with the packet.
  const Decoded d = decode(AzimuthInterpolation::kFiringTime, false);
  ASSERT_GE(d.rotations.size(), 1U);
  const PointCloud& ours = d.rotations.front().cloud;
  const auto nn = nearest_distances(ours, reference_);
  std::vector<double> sorted = nn;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double max = sorted.back();
  std::cout << "[golden/firing-time] points " << ours.points.size() << " median nn " << median << " max nn " << max << "\n";
  EXPECT_LE(static_cast<double>(reference_.points.size() - ours.points.size()), 0.01 * static_cast<double>(reference_.points.size()));
  EXPECT_LT(median, 0.01);
  EXPECT_LT(max, 0.08);
}

TEST_F(NebulaGolden, PcapCopyDecodesLikeTheBag) {
  const auto pcap = bag_ / "nebula_vlp32c_converted.pcap";
  if (!std::filesystem::exists(pcap)) {
    GTEST_SKIP() << "shared data missing: " << pcap;
  }
  DecoderConfig dc;
  dc.model = VelodyneModel::kVlp32c;
  dc.azimuth_interpolation = AzimuthInterpolation::kNebulaCompatible;
  dc.min_range_m = 0.4;
  dc.max_range_m = 50.0;
  dc.cloud_min_angle_deg = 270.0;
  dc.cloud_max_angle_deg = 90.0;
  VelodyneDecoder decoder(dc, lidar_io::load_calibration_file(calibration_, VelodyneModel::kVlp32c));
  AssemblerConfig ac;
  ac.cut_angle_deg = 180.0;
  ac.cut_on_packet_boundary = true;
  lidar_io::PcapPacketSource source(pcap, {});
  const Decoded d = decode_all(source, decoder, ac);
  ASSERT_GE(d.rotations.size(), 1U);
  EXPECT_EQ(d.rotations.front().cloud.points.size(), reference_.points.size());
}

struct SanityCase {
  const char* file;
  VelodyneModel model;
  std::size_t rings;
  double max_range_m;
  double min_sector_deg;  ///< azimuth covered by the capture
};

void check_capture_geometry(const SanityCase& c) {
  const auto path = shared_data(std::filesystem::path("lidar") / c.file);
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "shared data missing: " << path;
  }
  DecoderConfig dc;
  dc.model = c.model;
  dc.time_source = PacketTimeSource::kSensorTopOfHour;  // the firing clock, free of capture jitter
  const Calibration cal = default_calibration(c.model);
  VelodyneDecoder decoder(dc, cal);
  lidar_io::PcapPacketSource source(path, {});
  const Decoded d = decode_all(source, decoder, AssemblerConfig{});
  EXPECT_GT(d.decoder.data_packets, 80U);
  EXPECT_EQ(d.decoder.rejected_packets, 0U);
  std::size_t total = 0;
  std::set<std::uint16_t> rings;
  double sector_deg = 0.0;
  for (const auto& r : d.rotations) {
    const auto& pts = r.cloud.points;
    total += pts.size();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const auto& p = pts[i];
      rings.insert(p.ring);
      ASSERT_GT(p.distance_m, 0.4F);
      ASSERT_LT(p.distance_m, c.max_range_m);
      // Each point lies on its laser's cone: elevation = vert_correction.
      const double elevation = std::atan2(p.z_m, std::hypot(p.x_m, p.y_m));
      ASSERT_NEAR(elevation, cal.lasers[p.laser_id].vert_correction_rad, 1e-4) << c.file << " point " << i;
      // Within a rotation, time never runs backwards by more than a firing pair.
      if (i > 0) {
        ASSERT_GE(p.stamp_ns - pts[i - 1].stamp_ns, -60'000) << c.file;
      }
    }
    const double span_ns = static_cast<double>(pts.back().stamp_ns - pts.front().stamp_ns);
    EXPECT_LT(span_ns, 0.21e9);  // one rotation at >= 300 rpm
    sector_deg += (pts.back().firing_azimuth_cdeg - pts.front().firing_azimuth_cdeg + 36000) % 36000 / 100.0;
  }
  EXPECT_GT(total, 10'000U);
  EXPECT_EQ(rings.size(), c.rings);
  EXPECT_GT(sector_deg, c.min_sector_deg);
  EXPECT_LT(sector_deg, 450.0);
}

TEST(VelodyneCaptures, Vlp16PcapHasSaneGeometry) {
  check_capture_geometry({"velodyne_vlp16.pcap", VelodyneModel::kVlp16, 16, 130.0, 300.0});
}
TEST(VelodyneCaptures, Vlp16ExamplePcapHasSaneGeometry) {
  check_capture_geometry({"velodyne_example.pcap", VelodyneModel::kVlp16, 16, 130.0, 300.0});
}
TEST(VelodyneCaptures, Hdl32ePcapHasSaneGeometry) {
  // 91 packets of 12 firings at 0.166 deg (600 rpm): about half a turn.
  check_capture_geometry({"hdl32e_short.pcap", VelodyneModel::kHdl32e, 32, 130.0, 170.0});
}

}  // namespace
}  // namespace cooptraj::lidar
