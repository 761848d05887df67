#include "cooptraj/camera/camera.hpp"

#include <time.h>

#include <cctype>
#include <cmath>
#include <chrono>
#include <filesystem>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "cooptraj/common/error.hpp"

namespace cooptraj::camera {
namespace {

bool is_device(const std::string& source) {
  if (source.rfind("/dev/video", 0) == 0) return true;
  if (source.empty() || source.size() > 3) return false;
  for (const char c : source) {
    if (std::isdigit(static_cast<unsigned char>(c)) == 0) return false;
  }
  return true;
}

TimestampNs monotonic_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<TimestampNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

int fourcc_code(const std::string& fourcc, const std::string& key) {
  if (fourcc.size() != 4) throw ConfigError(key + ": a fourcc has 4 characters, got '" + fourcc + "'");
  return cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]);
}

}  // namespace

std::optional<std::vector<std::uint8_t>> encode_jpeg(const cv::Mat& image, int quality) {
  if (image.empty()) return std::nullopt;
  std::vector<std::uint8_t> out;
  try {
    if (!cv::imencode(".jpg", image, out, {cv::IMWRITE_JPEG_QUALITY, quality})) return std::nullopt;
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  return out;
}

Camera::Camera(CameraConfig config, const Clock& clock) : config_(std::move(config)), clock_(clock) {
  const std::string where = "camera '" + config_.source + "': ";
  if (config_.jpeg_quality < 1 || config_.jpeg_quality > 100) {
    throw ConfigError(where + "jpeg_quality must be in 1..100, got " + std::to_string(config_.jpeg_quality));
  }
  is_file_ = !is_device(config_.source);
  std::error_code ec;
  // Checked first: OpenCV would try every backend and print their complaints.
  if (is_file_ && !std::filesystem::is_regular_file(config_.source, ec)) throw IoError(where + "no such video file");
  bool opened = false;
  try {
    if (is_file_) {
      opened = capture_.open(config_.source, cv::CAP_ANY);
    } else {
      const std::string digits =
          config_.source.rfind("/dev/video", 0) == 0 ? config_.source.substr(10) : config_.source;
      int index = -1;
      try {
        index = std::stoi(digits);
      } catch (const std::exception&) {
        throw IoError(where + "expected /dev/video<N>");
      }
      opened = capture_.open(index, cv::CAP_V4L2);
    }
  } catch (const cv::Exception& e) {
    throw IoError(where + "cannot open: " + e.what());
  }
  if (!opened || !capture_.isOpened()) {
    throw IoError(where + (is_file_ ? "cannot open video file" : "cannot open V4L2 device"));
  }
  if (!is_file_) {
    if (!config_.fourcc.empty()) capture_.set(cv::CAP_PROP_FOURCC, fourcc_code(config_.fourcc, "camera.fourcc"));
    if (config_.width > 0) capture_.set(cv::CAP_PROP_FRAME_WIDTH, config_.width);
    if (config_.height > 0) capture_.set(cv::CAP_PROP_FRAME_HEIGHT, config_.height);
    if (config_.fps > 0) capture_.set(cv::CAP_PROP_FPS, config_.fps);
    // V4L2 buffer stamps are CLOCK_MONOTONIC: shift them onto the epoch clock.
    base_ns_ = clock_.now_ns() - monotonic_now_ns();
  } else {
    file_opened_wall_ns_ = clock_.now_ns();
    base_ns_ = config_.file_start_ns != 0 ? config_.file_start_ns : file_opened_wall_ns_;
  }
}

double Camera::fps() const {
  const double f = capture_.get(cv::CAP_PROP_FPS);
  return std::isfinite(f) && f > 0.0 ? f : 0.0;
}

Result<CameraFrame> Camera::read() {
  if (ended_) return Status{StatusCode::kUnavailable, "end of video"};
  CameraFrame frame;
  bool ok = false;
  try {
    ok = capture_.read(frame.image);
  } catch (const cv::Exception& e) {
    ++counters_.read_failures;
    return Status{StatusCode::kIoError, std::string("read failed: ") + e.what()};
  }
  if (!ok || frame.image.empty()) {
    if (is_file_) {
      ended_ = true;
      return Status{StatusCode::kUnavailable, "end of video"};
    }
    ++counters_.read_failures;
    return Status{StatusCode::kUnavailable, "no frame from the camera"};
  }
  const double position_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
  // A live V4L2 capture reports 0 before the first stamped buffer: no stamp.
  if (is_file_ || position_ms > 0.0) frame.sensor_stamp_ns = sensor_stamp_from_position(position_ms, base_ns_);
  if (is_file_ && config_.file_realtime && frame.sensor_stamp_ns) {
    const TimestampNs due = file_opened_wall_ns_ + (*frame.sensor_stamp_ns - base_ns_);
    const DurationNs wait = due - clock_.now_ns();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }
  frame.receive_stamp_ns = clock_.now_ns();
  frame.index = next_index_++;
  if (frame.sensor_stamp_ns) {
    if (last_sensor_ns_ && *frame.sensor_stamp_ns < *last_sensor_ns_) ++counters_.stamp_backward;
    last_sensor_ns_ = frame.sensor_stamp_ns;
  }
  const std::optional<TimestampNs> stamp =
      select_stamp(config_.stamp_source, frame.sensor_stamp_ns, frame.receive_stamp_ns);
  if (!stamp) {
    ++counters_.missing_sensor_stamp;
    return Status{StatusCode::kNotFound, "frame has no sensor stamp"};
  }
  frame.stamp_ns = *stamp;
  ++counters_.frames;
  return frame;
}

Result<CompressedImage> Camera::compress(const CameraFrame& frame) {
  std::optional<std::vector<std::uint8_t>> bytes = encode_jpeg(frame.image, config_.jpeg_quality);
  if (!bytes) {
    ++counters_.encode_failures;
    return Status{StatusCode::kInternal, "JPEG encoding failed"};
  }
  CompressedImage image;
  image.header.sensor_stamp_ns = frame.stamp_ns;
  image.header.receive_stamp_ns = frame.receive_stamp_ns;
  image.header.frame_id = config_.frame_id;
  image.header.sequence_number = static_cast<std::uint32_t>(frame.index);
  image.format = "jpeg";
  image.width = static_cast<std::uint32_t>(frame.image.cols);
  image.height = static_cast<std::uint32_t>(frame.image.rows);
  image.data = std::move(*bytes);
  return image;
}

VideoRecorder::VideoRecorder(const std::string& path, const std::string& fourcc, double fps, cv::Size size)
    : path_(path), size_(size) {
  const int code = fourcc_code(fourcc, "camera.record_fourcc");
  std::error_code ec;
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec)) {
    throw IoError(path + ": cannot write video: no directory " + parent.string());
  }
  if (!(fps > 0.0)) throw ConfigError(path + ": recording frame rate must be > 0");
  bool opened = false;
  try {
    opened = writer_.open(path, code, fps, size, true);
  } catch (const cv::Exception& e) {
    throw IoError(path + ": cannot write video: " + e.what());
  }
  if (!opened) throw IoError(path + ": cannot write video (fourcc " + fourcc + ")");
  const std::string sidecar = sidecar_path_for(path);
  sidecar_.open(sidecar, std::ios::trunc);
  if (!sidecar_) throw IoError(sidecar + ": cannot write timestamp sidecar");
  sidecar_ << sidecar_header() << '\n';
}

Status VideoRecorder::write(const CameraFrame& frame) {
  if (frame.image.size() != size_) return {StatusCode::kInvalidArgument, "frame size differs from the recording's"};
  if (frame.image.type() != CV_8UC3) return {StatusCode::kInvalidArgument, "frame is not 8-bit BGR"};
  writer_.write(frame.image);
  sidecar_ << sidecar_row({written_, frame.sensor_stamp_ns, frame.receive_stamp_ns}) << '\n';
  if (!sidecar_) return {StatusCode::kIoError, sidecar_path_for(path_) + ": write failed"};
  ++written_;
  return Status::ok();
}

void VideoRecorder::close() {
  if (writer_.isOpened()) writer_.release();
  if (sidecar_.is_open()) sidecar_.close();
}

}  // namespace cooptraj::camera
