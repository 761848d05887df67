// Lidar decoding benchmarks.
//
// Cases (stable names, read by cooptraj_bench_summary; one item = one rotation, in ms):
//   decode_rotation_vlp32c                              decode one VLP-32C rotation (181 packets
//                                                       of 12 x 32 returns at 600 rpm) with the
//                                                       table-driven VelodyneDecoder
//   decode_rotation_vlp32c__baseline_trig_per_point     the same packets through a straightforward
//                                                       decoder that calls sin/cos per point
//
// Input: the real VLP-32C packets of ../shared/data/lidar/vlp32c_nebula (sensor FOV
// is the front half, so its 379 packets are repeated with shifted azimuths to fill
// whole rotations); without that folder, synthetic packets with the same layout.
// Both cases see the same bytes; the `points` counters show that they agree.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <vector>

#include "cooptraj/lidar/calibration.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"

namespace {

using namespace cooptraj::lidar;

constexpr std::size_t kPacketsPerRotation = 181;  // 36000 cdeg / (12 blocks x ~16.6 cdeg) at 600 rpm

std::vector<std::vector<std::uint8_t>> rotation_packets() {
  std::vector<std::vector<std::uint8_t>> real;
  // Read the real packets from the classic-pcap copy (42-byte Ethernet/IP/UDP headers).
  std::ifstream in(std::filesystem::path(COOPTRAJ_SHARED_DATA_DIR) / "lidar/vlp32c_nebula/nebula_vlp32c_converted.pcap",
                   std::ios::binary);
  if (in) {
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t off = 24;
    while (off + 16 <= bytes.size()) {
      std::uint32_t incl = 0;
      std::memcpy(&incl, bytes.data() + off + 8, 4);
      if (off + 16 + incl > bytes.size()) break;
      if (incl == 42 + 1206) {
        const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data() + off + 16 + 42);
        real.emplace_back(p, p + 1206);
      }
      off += 16 + incl;
    }
  }
  std::mt19937 rng(7);
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t i = 0; i < kPacketsPerRotation; ++i) {
    std::vector<std::uint8_t> p;
    if (!real.empty()) {
      p = real[i % real.size()];
    } else {
      p.assign(1206, 0);
      for (std::size_t b = 0; b < 12; ++b)
        for (std::size_t j = 0; j < 32; ++j) {
          const auto d = static_cast<std::uint16_t>(500 + rng() % 10000);
          p[b * 100 + 4 + 3 * j] = static_cast<std::uint8_t>(d);
          p[b * 100 + 5 + 3 * j] = static_cast<std::uint8_t>(d >> 8);
          p[b * 100 + 6 + 3 * j] = static_cast<std::uint8_t>(rng());
        }
      p[1204] = 0x37;
      p[1205] = 0x28;
    }
    for (std::size_t b = 0; b < 12; ++b) {  // a full turn of azimuths
      const auto az = static_cast<std::uint16_t>((i * 12 + b) * 36000 / (kPacketsPerRotation * 12));
      p[b * 100] = 0xFF;
      p[b * 100 + 1] = 0xEE;
      p[b * 100 + 2] = static_cast<std::uint8_t>(az);
      p[b * 100 + 3] = static_cast<std::uint8_t>(az >> 8);
    }
    out.push_back(std::move(p));
  }
  return out;
}

void decode_rotation_vlp32c(benchmark::State& state) {
  const auto packets = rotation_packets();
  DecoderConfig config;
  config.model = VelodyneModel::kVlp32c;
  VelodyneDecoder decoder(config, default_calibration(VelodyneModel::kVlp32c));
  std::vector<LidarPoint> points;
  points.reserve(kPacketsPerRotation * 384);
  for (auto _ : state) {
    points.clear();
    for (const auto& p : packets) (void)decoder.decode(p, 1'713'492'677'000'000'000, points);
    benchmark::DoNotOptimize(points.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
}

/// The straightforward decoder: the same geometry, sin/cos computed per point in double.
void decode_rotation_vlp32c__baseline_trig_per_point(benchmark::State& state) {
  const auto packets = rotation_packets();
  const Calibration cal = default_calibration(VelodyneModel::kVlp32c);
  std::vector<LidarPoint> points;
  points.reserve(kPacketsPerRotation * 384);
  for (auto _ : state) {
    points.clear();
    for (const auto& pkt : packets) {
      const std::uint32_t us = static_cast<std::uint32_t>(pkt[1200] | (pkt[1201] << 8) | (pkt[1202] << 16)) |
                               (static_cast<std::uint32_t>(pkt[1203]) << 24);
      for (std::size_t b = 0; b < 12; ++b) {
        const std::uint8_t* blk = pkt.data() + b * 100;
        if (blk[0] != 0xFF || blk[1] != 0xEE) continue;
        const double az = (blk[2] | (blk[3] << 8));
        const std::size_t nb = b < 11 ? b + 1 : b - 1;
        const double az_next = (pkt[nb * 100 + 2] | (pkt[nb * 100 + 3] << 8));
        const double step = std::fabs(std::fmod(az_next - az + 36000.0, 36000.0));
        for (std::size_t j = 0; j < 32; ++j) {
          const std::uint16_t raw = static_cast<std::uint16_t>(blk[4 + 3 * j] | (blk[5 + 3 * j] << 8));
          if (raw == 0) continue;
          const LaserCorrection& c = cal.lasers[j];
          const double d = raw * cal.distance_resolution_m + c.dist_correction_m;
          if (!(d > 0.4 && d < 200.0)) continue;
          const double a = ((az + step * static_cast<double>(j / 2) * 2.304 / 55.296) / 100.0) * std::numbers::pi / 180.0 -
                           c.rot_correction_rad;
          const double xy = d * std::cos(c.vert_correction_rad);
          LidarPoint p;
          p.x_m = static_cast<float>(xy * std::cos(a));
          p.y_m = static_cast<float>(-xy * std::sin(a));
          p.z_m = static_cast<float>(d * std::sin(c.vert_correction_rad));
          p.intensity = blk[6 + 3 * j];
          p.ring = static_cast<std::uint16_t>(c.ring);
          p.stamp_ns = static_cast<std::int64_t>(us) * 1000 +
                       static_cast<std::int64_t>((b * 55.296 + static_cast<double>(j / 2) * 2.304) * 1000.0);
          points.push_back(p);
        }
      }
    }
    benchmark::DoNotOptimize(points.data());
  }
  state.counters["points"] = static_cast<double>(points.size());
}

BENCHMARK(decode_rotation_vlp32c)->Unit(benchmark::kMillisecond);
BENCHMARK(decode_rotation_vlp32c__baseline_trig_per_point)->Unit(benchmark::kMillisecond);

}  // namespace
