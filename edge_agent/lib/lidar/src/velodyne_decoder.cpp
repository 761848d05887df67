// Velodyne data packet decoding with precomputed tables.

#include "cooptraj/lidar/velodyne_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::lidar {
namespace {

constexpr std::size_t kBlockBytes = 100;
constexpr std::size_t kTimestampOffset = 1200;
constexpr std::size_t kReturnModeOffset = 1204;
constexpr std::size_t kProductIdOffset = 1205;
constexpr std::uint16_t kUpperBlockFlag = 0xEEFF;  // bytes FF EE read little-endian
constexpr std::uint8_t kModeStrongest = 0x37;
constexpr std::uint8_t kModeLast = 0x38;
constexpr std::uint8_t kModeDual = 0x39;
constexpr std::int64_t kNsPerHour = 3'600'000'000'000;

inline std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
inline std::uint32_t u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

/// Firing timing of one model (user manuals).
struct Timing {
  double block_us;     ///< time between successive blocks (single return)
  double slot_us;      ///< time between successive firing slots
  double sequence_us;  ///< one firing sequence
};

Timing timing_of(VelodyneModel model) {
  switch (model) {
    case VelodyneModel::kVlp16:  // two sequences per block
      return {.block_us = 110.592, .slot_us = 2.304, .sequence_us = 55.296};
    case VelodyneModel::kVlp32c: return {.block_us = 55.296, .slot_us = 2.304, .sequence_us = 55.296};
    case VelodyneModel::kHdl32e: return {.block_us = 46.080, .slot_us = 1.152, .sequence_us = 46.080};
  }
  return {.block_us = 55.296, .slot_us = 2.304, .sequence_us = 55.296};
}

}  // namespace

VelodyneDecoder::VelodyneDecoder(const DecoderConfig& config, Calibration calibration)
    : config_(config), calibration_(std::move(calibration)) {
  const std::size_t n_lasers = laser_count(config_.model);
  if (calibration_.lasers.size() != n_lasers) {
    throw ConfigError(std::string("calibration has ") + std::to_string(calibration_.lasers.size()) +
                      " lasers, a " + to_string(config_.model) + " has " + std::to_string(n_lasers));
  }
  if (!(config_.min_range_m >= 0.0 && config_.max_range_m > config_.min_range_m)) {
    throw ConfigError("lidar range limits must satisfy 0 <= min_range < max_range");
  }
  auto angle_ok = [](double a) { return a >= 0.0 && a <= 360.0; };
  if (!angle_ok(config_.cloud_min_angle_deg) || !angle_ok(config_.cloud_max_angle_deg)) {
    throw ConfigError("cloud angles must be within [0, 360] deg");
  }
  if (!(calibration_.distance_resolution_m > 0.0)) throw ConfigError("distance resolution must be positive");
  calibration_.finalize();

  lasers_.resize(n_lasers);
  for (std::size_t i = 0; i < n_lasers; ++i) {
    const LaserCorrection& c = calibration_.lasers[i];
    LaserTable& t = lasers_[i];
    t.cos_vert = static_cast<float>(std::cos(c.vert_correction_rad));
    t.sin_vert = static_cast<float>(std::sin(c.vert_correction_rad));
    t.vert_offset_m = static_cast<float>(c.vert_offset_m);
    t.horiz_offset_m = static_cast<float>(c.horiz_offset_m);
    t.dist_correction_m = static_cast<float>(c.dist_correction_m);
    t.dist_correction_x_m = static_cast<float>(c.dist_correction_x_m);
    t.dist_correction_y_m = static_cast<float>(c.dist_correction_y_m);
    t.two_point = c.two_pt_correction_available;
    t.rot_correction_cdeg = static_cast<float>(c.rot_correction_rad * 180.0 / std::numbers::pi * 100.0);
    const double f = 1.0 - c.focal_distance / 13100.0;
    t.focal_offset = static_cast<float>(256.0 * f * f);
    t.focal_slope = static_cast<float>(c.focal_slope);
    t.min_intensity = static_cast<float>(c.min_intensity);
    t.max_intensity = static_cast<float>(c.max_intensity);
    t.ring = static_cast<std::uint16_t>(std::max(c.ring, 0));
  }
  cos_azimuth_.resize(36000);
  sin_azimuth_.resize(36000);
  for (std::size_t a = 0; a < 36000; ++a) {
    const double rad = static_cast<double>(a) * 0.01 * std::numbers::pi / 180.0;
    cos_azimuth_[a] = static_cast<float>(std::cos(rad));
    sin_azimuth_[a] = static_cast<float>(std::sin(rad));
  }

  const Timing timing = timing_of(config_.model);
  const bool nebula = config_.azimuth_interpolation == AzimuthInterpolation::kNebulaCompatible;
  for (std::size_t j = 0; j < kVelodyneChannelsPerBlock; ++j) {
    double within_block_us = 0.0;
    switch (config_.model) {
      case VelodyneModel::kVlp16:
        // Two firing sequences of 16 lasers per block.
        within_block_us = static_cast<double>(j / 16) * timing.sequence_us + static_cast<double>(j % 16) * timing.slot_us;
        laser_of_channel_[j] = static_cast<std::uint16_t>(j % 16);
        break;
      case VelodyneModel::kVlp32c:
        within_block_us = static_cast<double>(j / 2) * timing.slot_us;  // lasers fire in pairs
        laser_of_channel_[j] = static_cast<std::uint16_t>(j);
        break;
      case VelodyneModel::kHdl32e:
        within_block_us = static_cast<double>(j) * timing.slot_us;
        laser_of_channel_[j] = static_cast<std::uint16_t>(j);
        break;
    }
    double azimuth_us = within_block_us;
    if (nebula && config_.model == VelodyneModel::kVlp32c) azimuth_us = static_cast<double>(j) * timing.slot_us;
    azimuth_fraction_[j] = static_cast<float>(azimuth_us / timing.block_us);
    for (std::size_t dual = 0; dual < 2; ++dual) {
      for (std::size_t b = 0; b < kVelodyneBlocksPerPacket; ++b) {
        const double firing = static_cast<double>(dual != 0 ? b / 2 : b);
        time_offset_ns_[dual][b][j] = static_cast<std::int32_t>(std::lround((firing * timing.block_us + within_block_us) * 1000.0));
      }
    }
  }
  auto to_cdeg = [](double deg) { return static_cast<std::uint16_t>(std::lround(deg * 100.0)); };
  min_angle_cdeg_ = to_cdeg(config_.cloud_min_angle_deg);
  max_angle_cdeg_ = to_cdeg(config_.cloud_max_angle_deg);
  min_range_m_ = static_cast<float>(config_.min_range_m);
  max_range_m_ = static_cast<float>(config_.max_range_m);
  // Fastest rotation is 1200 rpm: one block spans at most 0.8 deg (VLP-16); a
  // larger step means a missing block or garbage, so the previous step is used.
  max_block_step_cdeg_ = 200.0F;
}

TimestampNs VelodyneDecoder::packet_time(std::span<const std::uint8_t> payload, TimestampNs receipt_ns) {
  if (config_.time_source == PacketTimeSource::kReceipt || payload.size() < kTimestampOffset + 4) return receipt_ns;
  const std::uint32_t us_past_hour = u32(payload.data() + kTimestampOffset);
  if (us_past_hour >= 3'600'000'000U) {
    ++stats_.bad_timestamp;
    return receipt_ns;
  }
  // Top of the hour from the receipt time; pick the hour that puts the sensor
  // time closest to the receipt time (handles the hour rollover either way).
  const std::int64_t hour_start = (receipt_ns >= 0 ? receipt_ns / kNsPerHour : (receipt_ns - kNsPerHour + 1) / kNsPerHour) * kNsPerHour;
  TimestampNs t = hour_start + static_cast<std::int64_t>(us_past_hour) * 1000;
  if (t - receipt_ns > kNsPerHour / 2) t -= kNsPerHour;
  else if (receipt_ns - t > kNsPerHour / 2) t += kNsPerHour;
  return t;
}

Status VelodyneDecoder::decode(std::span<const std::uint8_t> payload, TimestampNs receipt_ns, std::vector<LidarPoint>& out) {
  ++stats_.packets;
  if (payload.size() == kVelodynePositionPacketBytes) {
    ++stats_.position_packets;
    return Status::ok();
  }
  if (payload.size() != kVelodynePacketBytes) {
    ++stats_.rejected_packets;
    return {payload.size() < kVelodynePacketBytes ? StatusCode::kTruncated : StatusCode::kInvalidArgument,
            "velodyne packet has " + std::to_string(payload.size()) + " bytes, expected 1206"};
  }
  const std::uint8_t* raw = payload.data();
  // Validate blocks first so that a garbage payload appends nothing.
  std::array<bool, kVelodyneBlocksPerPacket> valid{};
  std::array<std::uint16_t, kVelodyneBlocksPerPacket> azimuth{};
  std::size_t n_valid = 0;
  for (std::size_t b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    const std::uint8_t* block = raw + b * kBlockBytes;
    azimuth[b] = u16(block + 2);
    valid[b] = u16(block) == kUpperBlockFlag && azimuth[b] < 36000;
    if (valid[b]) ++n_valid;
    else ++stats_.invalid_blocks;
  }
  if (n_valid == 0) {
    ++stats_.rejected_packets;
    return {StatusCode::kInvalidArgument, "velodyne packet has no valid data block"};
  }
  ++stats_.data_packets;

  const std::uint8_t mode_byte = raw[kReturnModeOffset];
  const std::uint8_t product = raw[kProductIdOffset];
  if ((product == 0x21 || product == 0x22 || product == 0x28) && product != product_id(config_.model)) {
    // Old VLP-16 firmware reports 0x21 too; decode as configured but count it.
    ++stats_.product_id_mismatch;
  }
  bool dual = false;
  ReturnType single_type = ReturnType::kStrongest;
  switch (mode_byte) {
    case kModeDual: dual = true; break;
    case kModeLast: single_type = ReturnType::kLast; break;
    case kModeStrongest: break;
    default: ++stats_.unknown_return_mode; break;
  }
  if (!dual && config_.return_selection != ReturnSelection::kDual &&
      ((single_type == ReturnType::kLast) != (config_.return_selection == ReturnSelection::kLast))) {
    ++stats_.return_mode_mismatch;
  }

  const TimestampNs packet_ns = packet_time(payload, receipt_ns);
  const bool nebula = config_.azimuth_interpolation == AzimuthInterpolation::kNebulaCompatible;
  const std::size_t stride = dual ? 2 : 1;
  const auto& time_offsets = time_offset_ns_[dual ? 1 : 0];
  const bool wrap_sector = min_angle_cdeg_ > max_angle_cdeg_;
  const float resolution = static_cast<float>(calibration_.distance_resolution_m);

  // Azimuth step to the next firing for each block.
  std::array<float, kVelodyneBlocksPerPacket> step{};
  float last_step = 0.0F;
  bool have_step = false;
  for (std::size_t b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    const std::size_t next = b + stride;
    if (next < kVelodyneBlocksPerPacket && valid[b] && valid[next]) {
      const float s = static_cast<float>((36000 + azimuth[next] - azimuth[b]) % 36000);
      if (s <= max_block_step_cdeg_) {
        step[b] = s;
        last_step = s;
        have_step = true;
        continue;
      }
    }
    step[b] = -1.0F;  // filled below
  }
  for (std::size_t b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    if (step[b] >= 0.0F) {
      last_step = step[b];
      continue;
    }
    step[b] = have_step ? last_step : 0.0F;
  }
  if (nebula && config_.model == VelodyneModel::kVlp32c && !dual && valid[kVelodyneBlocksPerPacket - 1]) {
    step[kVelodyneBlocksPerPacket - 1] = 0.0F;
  }

  out.reserve(out.size() + kVelodyneBlocksPerPacket * kVelodyneChannelsPerBlock);
  for (std::size_t b = 0; b < kVelodyneBlocksPerPacket; ++b) {
    if (!valid[b]) continue;
    const std::uint16_t az = azimuth[b];
    const bool in_sector = wrap_sector ? (az <= max_angle_cdeg_ || az >= min_angle_cdeg_)
                                       : (az >= min_angle_cdeg_ && az <= max_angle_cdeg_);
    const std::uint8_t* data = raw + b * kBlockBytes + 4;
    const bool odd = (b % 2) == 1;
    const std::uint8_t* partner = nullptr;
    if (dual) {
      const std::size_t other = odd ? b - 1 : b + 1;
      if (valid[other]) partner = raw + other * kBlockBytes + 4;
    }
    for (std::size_t j = 0; j < kVelodyneChannelsPerBlock; ++j) {
      const std::uint8_t* d = data + 3 * j;
      const std::uint16_t raw_distance = u16(d);
      const std::uint8_t reflectivity = d[2];
      ReturnType type = single_type;
      if (dual) {
        // Even block: last echo; odd block: strongest (second strongest when
        // the last echo is also the strongest).
        const std::uint16_t other_distance = partner != nullptr ? u16(partner + 3 * j) : 0;
        const std::uint8_t other_reflectivity = partner != nullptr ? partner[3 * j + 2] : 0;
        const bool identical = partner != nullptr && other_distance == raw_distance && other_reflectivity == reflectivity;
        if (config_.return_selection == ReturnSelection::kLast && odd) continue;
        if (config_.return_selection == ReturnSelection::kStrongest) {
          // Keep the brighter echo of the pair (ties and missing echoes: the last echo).
          if (partner != nullptr) {
            const std::uint16_t d_even = odd ? other_distance : raw_distance;
            const std::uint16_t d_odd = odd ? raw_distance : other_distance;
            const std::uint8_t r_even = odd ? other_reflectivity : reflectivity;
            const std::uint8_t r_odd = odd ? reflectivity : other_reflectivity;
            const bool keep_odd = (r_odd > r_even && d_odd != 0) || d_even == 0;
            if (keep_odd != odd) continue;
          }
          type = ReturnType::kStrongest;
        } else if (config_.return_selection == ReturnSelection::kDual) {
          if (odd && identical) {
            ++stats_.dual_duplicates;
            continue;
          }
          if (odd) type = ReturnType::kSecondStrongest;
          else type = (identical || reflectivity >= other_reflectivity) ? ReturnType::kStrongestAndLast : ReturnType::kLast;
          if (odd && reflectivity > other_reflectivity) type = ReturnType::kStrongest;
        } else {
          type = ReturnType::kLast;
        }
      }
      if (raw_distance == 0) {
        ++stats_.no_return;
        continue;
      }
      const LaserTable& laser = lasers_[laser_of_channel_[j]];
      const float distance = static_cast<float>(raw_distance) * resolution + laser.dist_correction_m;
      if (!(distance > min_range_m_ && distance < max_range_m_)) {
        ++stats_.out_of_range;
        continue;
      }
      if (!in_sector) {
        ++stats_.outside_sector;
        continue;
      }
      float az_f = static_cast<float>(az) + step[b] * azimuth_fraction_[j] - laser.rot_correction_cdeg;
      if (az_f < 0.0F) az_f += 36000.0F;
      // Round to the 0.01 deg table (az_f >= 0, so +0.5 and truncation rounds).
      std::uint32_t az_index = static_cast<std::uint32_t>(az_f + 0.5F);
      while (az_index >= 36000U) az_index -= 36000U;
      const float cos_rot = cos_azimuth_[az_index];
      const float sin_rot = sin_azimuth_[az_index];
      float distance_x = distance;
      float distance_y = distance;
      if (laser.two_point) {
        // Two-point range correction (HDL-32E / HDL-64E calibrations).
        float xy = distance * laser.cos_vert - laser.vert_offset_m * laser.sin_vert;
        const float xx = std::fabs(xy * sin_rot - laser.horiz_offset_m * cos_rot);
        const float yy = std::fabs(xy * cos_rot + laser.horiz_offset_m * sin_rot);
        const float corr_x = (laser.dist_correction_m - laser.dist_correction_x_m) * (xx - 2.4F) / (25.04F - 2.4F) +
                             laser.dist_correction_x_m - laser.dist_correction_m;
        const float corr_y = (laser.dist_correction_m - laser.dist_correction_y_m) * (yy - 1.93F) / (25.04F - 1.93F) +
                             laser.dist_correction_y_m - laser.dist_correction_m;
        distance_x += corr_x;
        distance_y += corr_y;
      }
      const float xy_x = distance_x * laser.cos_vert - laser.vert_offset_m * laser.sin_vert;
      const float xy_y = distance_y * laser.cos_vert - laser.vert_offset_m * laser.sin_vert;
      // Velodyne frame (x right, y forward) rotated into x forward, y left.
      const float vx = xy_x * sin_rot - laser.horiz_offset_m * cos_rot;
      const float vy = xy_y * cos_rot + laser.horiz_offset_m * sin_rot;
      LidarPoint p;
      p.x_m = vy;
      p.y_m = -vx;
      p.z_m = distance_y * laser.sin_vert + laser.vert_offset_m * laser.cos_vert;
      float intensity = static_cast<float>(reflectivity);
      if (laser.focal_slope != 0.0F) {
        const float r = 1.0F - static_cast<float>(raw_distance) / 65535.0F;
        intensity += laser.focal_slope * std::fabs(laser.focal_offset - 256.0F * r * r);
      }
      p.intensity = std::clamp(intensity, laser.min_intensity, laser.max_intensity);
      p.distance_m = distance;
      p.azimuth_deg = static_cast<float>(az_index) * 0.01F;
      p.ring = laser.ring;
      p.laser_id = laser_of_channel_[j];
      p.firing_azimuth_cdeg = az;
      p.return_type = type;
      p.stamp_ns = packet_ns + time_offsets[b][j];
      out.push_back(p);
      ++stats_.points;
    }
  }
  return Status::ok();
}

}  // namespace cooptraj::lidar
