// libFuzzer harness: the Velodyne packet decoder (all models, all return
// selections), the rotation assembler and the VelodyneScan CDR parser.
// Input byte 0 picks model / return selection / interpolation; the rest is
// the payload (also parsed as a CDR VelodyneScan whose packets are decoded).

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <vector>

#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/lidar/velodyne_scan_cdr.hpp"

using namespace cooptraj::lidar;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t selector = data[0];
  DecoderConfig config;
  config.model = static_cast<VelodyneModel>(selector % 3);
  config.return_selection = static_cast<ReturnSelection>((selector / 3) % 3);
  config.azimuth_interpolation = (selector & 0x10) != 0 ? AzimuthInterpolation::kNebulaCompatible : AzimuthInterpolation::kFiringTime;
  if ((selector & 0x20) != 0) {
    config.cloud_min_angle_deg = 270.0;
    config.cloud_max_angle_deg = 90.0;
  }
  // Building the tables is costly: one decoder per configuration, reused.
  static std::map<std::uint8_t, std::unique_ptr<VelodyneDecoder>> decoders;
  const auto key = static_cast<std::uint8_t>(static_cast<int>(config.model) + 3 * static_cast<int>(config.return_selection) +
                                             9 * ((selector & 0x10) != 0 ? 1 : 0) + 18 * ((selector & 0x20) != 0 ? 1 : 0));
  auto& slot = decoders[key];
  if (!slot) slot = std::make_unique<VelodyneDecoder>(config, default_calibration(config.model));
  VelodyneDecoder& decoder = *slot;
  AssemblerConfig ac;
  ac.cut_angle_deg = (selector & 0x40) != 0 ? 180.0 : 0.0;
  ac.cut_on_packet_boundary = (selector & 0x80) != 0;
  RotationAssembler assembler(ac);
  std::vector<LidarPoint> points;
  std::vector<Rotation> done;
  const std::span<const std::uint8_t> payload(data + 1, size - 1);
  // Decode the raw payload, and 1206-byte windows of it.
  (void)decoder.decode(payload, 1'700'000'000'000'000'000 + static_cast<std::int64_t>(size), points);
  for (std::size_t off = 0; off + kVelodynePacketBytes <= payload.size(); off += kVelodynePacketBytes) {
    (void)decoder.decode(payload.subspan(off, kVelodynePacketBytes), static_cast<std::int64_t>(off) * 1000, points);
  }
  auto scan = parse_velodyne_scan_cdr(payload);
  if (scan) {
    for (const auto& p : scan->packets) (void)decoder.decode(p.data, p.stamp_ns, points);
  }
  assembler.add(points, done);
  (void)assembler.flush();
  return 0;
}
