#pragma once
/// @file camera.hpp
/// USB / V4L2 cameras and video files through OpenCV (the paper's front and
/// rear cameras): timestamped frames, optional JPEG compression for
/// publishing, and recording to video with a timestamp sidecar.

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "cooptraj/camera/stamping.hpp"
#include "cooptraj/common/clock.hpp"
#include "cooptraj/common/status.hpp"

namespace cooptraj::config {
class Node;
}

namespace cooptraj::camera {

/// One camera's configuration (the `camera` YAML section).
struct CameraConfig {
  /// "/dev/video0" or "0" (a V4L2 camera) or a video file path.
  std::string source = "/dev/video0";
  std::string frame_id = "camera_front";  ///< header.frame_id of the images
  int width = 0;                          ///< requested capture width [px]; 0 = device default
  int height = 0;                         ///< requested capture height [px]; 0 = device default
  double fps = 0.0;                       ///< requested capture rate [Hz]; 0 = device default
  std::string fourcc;                     ///< requested V4L2 pixel format, e.g. "MJPG"; empty = default
  StampSource stamp_source = StampSource::kSensorElseReceive;  ///< which stamp the output carries
  /// Epoch time of a video file's first frame [ns]: file sensor stamps are
  /// this plus the frame's position. 0 = the clock when the file was opened.
  TimestampNs file_start_ns = 0;
  bool file_realtime = false;  ///< pace a video file at its own frame rate (else as fast as read)
  bool jpeg = true;            ///< compress frames for publishing
  int jpeg_quality = 90;       ///< 1..100
  /// Record frames to this video (MJPG in .avi needs no extra codecs); empty = no recording.
  /// The sidecar goes to "<record_path>.stamps.csv".
  std::string record_path;
  std::string record_fourcc = "MJPG";
  double record_fps = 0.0;  ///< [Hz]; 0 = the capture rate, else 30
};

/// Binds every CameraConfig key; found by ADL. Defined in camera_config.cpp.
void bind(config::Node& node, CameraConfig& config);

/// One captured frame.
struct CameraFrame {
  cv::Mat image;                               ///< BGR, 8 bit
  std::uint64_t index = 0;                     ///< 0-based frame number since open
  std::optional<TimestampNs> sensor_stamp_ns;  ///< device / file stamp where the backend gives one
  TimestampNs receive_stamp_ns = 0;            ///< the clock when read() returned it
  TimestampNs stamp_ns = 0;                    ///< the stamp stamp_source selected
};

/// What a camera saw.
struct CameraCounters {
  std::uint64_t frames = 0;                ///< frames returned
  std::uint64_t read_failures = 0;         ///< grab/retrieve failed on a live camera or gave an empty image
  std::uint64_t missing_sensor_stamp = 0;  ///< frames rejected because stamp_source = sensor and there was none
  std::uint64_t stamp_backward = 0;        ///< sensor stamps that went back (kept, counted)
  std::uint64_t encode_failures = 0;       ///< JPEG encodes that failed
};

/// A camera or video file.
class Camera {
 public:
  /// Opens the source (V4L2 for "/dev/videoN" or a number, else a file).
  /// Throws cooptraj::IoError "camera '<source>': no such video file" / "...: cannot open ..." and
  /// cooptraj::ConfigError for a bad jpeg_quality or fourcc.
  Camera(CameraConfig config, const Clock& clock);

  /// The next frame. kUnavailable at the end of a file (see at_end()) or when
  /// a live camera gave nothing (counted); kNotFound when stamp_source =
  /// sensor and the frame has no sensor stamp (counted).
  [[nodiscard]] Result<CameraFrame> read();
  /// `frame` as a JPEG message (header stamps: sensor = the selected stamp,
  /// receive = the receive stamp). kInternal when OpenCV cannot encode it.
  [[nodiscard]] Result<CompressedImage> compress(const CameraFrame& frame);
  [[nodiscard]] bool at_end() const noexcept { return ended_; }
  [[nodiscard]] const CameraCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] bool is_file() const noexcept { return is_file_; }
  /// Frame rate the backend reports [Hz], 0 when unknown.
  [[nodiscard]] double fps() const;

 private:
  CameraConfig config_;
  const Clock& clock_;
  cv::VideoCapture capture_;
  bool is_file_ = false;
  bool ended_ = false;
  TimestampNs base_ns_ = 0;  ///< epoch ns of position 0 (file start, or monotonic -> realtime offset)
  std::uint64_t next_index_ = 0;
  std::optional<TimestampNs> last_sensor_ns_;
  TimestampNs file_opened_wall_ns_ = 0;
  CameraCounters counters_;
};

/// Encodes `image` as JPEG (quality 1..100). nullopt when OpenCV fails.
[[nodiscard]] std::optional<std::vector<std::uint8_t>> encode_jpeg(const cv::Mat& image, int quality);

/// Writes frames to a video file and their stamps to "<path>.stamps.csv".
class VideoRecorder {
 public:
  /// Opens both files. Throws cooptraj::IoError naming the file that cannot
  /// be written, cooptraj::ConfigError for a fourcc that is not 4 characters.
  VideoRecorder(const std::string& path, const std::string& fourcc, double fps, cv::Size size);
  /// Appends a frame (resized images are rejected: kInvalidArgument).
  [[nodiscard]] Status write(const CameraFrame& frame);
  /// Flushes and closes (also done by the destructor).
  void close();
  [[nodiscard]] std::uint64_t frames_written() const noexcept { return written_; }

 private:
  std::string path_;
  cv::VideoWriter writer_;
  std::ofstream sidecar_;
  cv::Size size_;
  std::uint64_t written_ = 0;
};

}  // namespace cooptraj::camera
