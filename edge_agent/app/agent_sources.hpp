#pragma once
/// @file agent_sources.hpp
/// The sensor agent's inputs, opened from its configuration: the LiDAR packet
/// source and decoder, the GNSS/INS sample source, the CAN database, the pose
/// buffer settings and a surveyed (fixed) pose. Every opener checks its file
/// first and throws one error naming the config key and the resolved path.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "agent_state.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/edge/pose_buffer.hpp"
#include "cooptraj/edge/sensor_config.hpp"
#include "cooptraj/geodesy/geodesy.hpp"
#include "cooptraj/gnss/sample.hpp"
#include "cooptraj/gnss_io/byte_source.hpp"
#include "cooptraj/lidar/rotation_assembler.hpp"
#include "cooptraj/lidar/velodyne_decoder.hpp"
#include "cooptraj/lidar_io/packet_source.hpp"

namespace cooptraj::edge {

/// `path`, which must be a regular file; else IoError naming `key` and the path.
std::filesystem::path existing(const std::filesystem::path& path, const char* key);
/// `path`, a rosbag2 bag (directory or .db3) that must exist; else IoError naming `key` and the path.
std::filesystem::path existing_bag(const std::filesystem::path& path, const char* key);

/// The LiDAR packet source of `s.input` (rosbag2, pcap: paced by the caller; udp: live).
std::unique_ptr<lidar_io::PacketSource> open_lidar(const LidarSection& s, const std::filesystem::path& data_dir);
/// The Velodyne decoder of `s` (model, calibration file, returns, ranges).
lidar::VelodyneDecoder make_decoder(const LidarSection& s);
/// Rotation cuts as decode-lidar and detect make them.
lidar::AssemblerConfig assembler_config(const LidarSection& s);

/// GNSS samples from a CSV table or a byte stream.
class GnssSampleSource {
 public:
  virtual ~GnssSampleSource() = default;
  /// The next sample; nullopt when none is ready now (or the input ended: `ended()`).
  virtual std::optional<gnss::GnssSample> next() = 0;
  [[nodiscard]] virtual bool ended() const = 0;
  [[nodiscard]] virtual bool live() const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  /// Decode problems so far (malformed rows, bad checksums, truncated messages).
  [[nodiscard]] virtual std::uint64_t problems() const = 0;
  /// Damaged records a recorded input (a capture) passed over, and the bytes skipped.
  [[nodiscard]] virtual gnss_io::SourceDamage damage() const { return {}; }
  /// Records the raw bytes read from now on (before the first next()); `clock` stamps
  /// what has no stamp of its own. Both must outlive the source.
  void record_to(Recording* recording, const Clock& clock) {
    recording_ = recording;
    clock_ = &clock;
  }

 protected:
  Recording* recording_ = nullptr;
  const Clock* clock_ = nullptr;  ///< set with recording_
};

/// The GNSS/INS source of `s` (INS CSV table, or a NovAtel / NMEA byte stream from file, rosbag2,
/// pcap, UDP, TCP or serial).
std::unique_ptr<GnssSampleSource> open_gnss(const GnssSection& s, const std::filesystem::path& data_dir);
/// The stamp that places a GNSS sample on the data's timeline (receipt, else sensor time).
std::optional<TimestampNs> sample_stamp(const gnss::GnssSample& s);
PoseBufferConfig pose_buffer_config(const GnssSection& s);
/// T_map_body of a surveyed agent, or nullopt without a fixed_pose section.
std::optional<Pose3D> fixed_pose_in_map(const FixedPoseSection& f, const geodesy::MapFrame& map_frame);

/// The DBC file at `path` (must exist and define messages; key can.dbc).
can::DbcDatabase load_dbc(const std::filesystem::path& path);

}  // namespace cooptraj::edge
