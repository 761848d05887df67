#pragma once
/// @file stamping.hpp
/// The pure parts of the camera driver: which stamp a frame carries, the
/// compressed-image message and the timestamp sidecar of a recording.

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/status.hpp"
#include "cooptraj/common/stamp_source.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::camera {

/// A compressed camera frame: the message published on topics::kCameraImage.
using cooptraj::CompressedImage;

/// Which stamp a frame's output (header.sensor_stamp_ns of published images,
/// CameraFrame::stamp_ns) carries (shared with the other drivers): kReceive =
/// the host clock when the frame was read, kSensor = the device / file stamp.
using cooptraj::parse_stamp_source;
using cooptraj::select_stamp;
using cooptraj::StampSource;
using cooptraj::to_string;

/// Sensor stamp from a capture position (OpenCV CAP_PROP_POS_MSEC) [ms] and
/// the epoch time of position 0 [ns]. nullopt for a negative or non-finite
/// position (the backend gave none).
[[nodiscard]] std::optional<TimestampNs> sensor_stamp_from_position(double position_ms, TimestampNs base_ns) noexcept;

/// One row of a recording's timestamp sidecar.
struct SidecarRow {
  std::uint64_t frame_index = 0;               ///< 0-based frame number in the video
  std::optional<TimestampNs> sensor_stamp_ns;  ///< empty cell when the device gave none
  TimestampNs receive_stamp_ns = 0;
  bool operator==(const SidecarRow&) const = default;
};

/// "frame_index,sensor_stamp_ns,receive_stamp_ns" (no newline).
[[nodiscard]] std::string sidecar_header();
/// One sidecar line (no newline).
[[nodiscard]] std::string sidecar_row(const SidecarRow& row);
/// Parses one sidecar line. kInvalidArgument for a malformed line.
[[nodiscard]] Result<SidecarRow> parse_sidecar_row(std::string_view line);

/// A whole sidecar: rows, and bad lines counted (never fatal).
struct Sidecar {
  std::vector<SidecarRow> rows;
  std::uint64_t rejected_lines = 0;
  bool header_ok = false;  ///< the first line was sidecar_header()
};
/// Reads a sidecar from `input`.
[[nodiscard]] Sidecar read_sidecar(std::istream& input);

/// Sidecar path for a recording: "<video path>.stamps.csv".
[[nodiscard]] std::string sidecar_path_for(std::string_view video_path);

}  // namespace cooptraj::camera
