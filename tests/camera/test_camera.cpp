// Camera driver over a video file the test writes: frame stamps from the file
// position, the stamping policy, JPEG frames, recording with a sidecar.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cooptraj/camera/camera.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::camera {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr double kFps = 10.0;
constexpr int kFrames = 12;

/// A frame whose brightness encodes its index, so order can be checked after
/// lossy compression.
cv::Mat synthetic_frame(int index) {
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(index * 20, 255 - index * 20, 128));
  cv::rectangle(image, cv::Rect(10 + index * 5, 20, 30, 30), cv::Scalar(255, 255, 255), cv::FILLED);
  return image;
}

class CameraFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cooptraj_camera_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    video_ = (dir_ / "input.avi").string();
    cv::VideoWriter writer(video_, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps, cv::Size(kWidth, kHeight));
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write MJPG .avi";
    for (int i = 0; i < kFrames; ++i) writer.write(synthetic_frame(i));
    writer.release();
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::string video_;
};

TEST_F(CameraFile, ReadsEveryFrameWithFilePositionStamps) {
  ManualClock clock(5'000 * kNsPerSecond);
  CameraConfig config;
  config.source = video_;
  config.file_start_ns = 1'000 * kNsPerSecond;
  Camera camera(config, clock);
  EXPECT_TRUE(camera.is_file());
  EXPECT_NEAR(camera.fps(), kFps, 1e-6);
  std::vector<CameraFrame> frames;
  while (true) {
    clock.advance_ns(kNsPerMs);
    auto f = camera.read();
    if (!f) {
      EXPECT_EQ(f.status().code(), StatusCode::kUnavailable);
      break;
    }
    frames.push_back(std::move(f).value());
  }
  EXPECT_TRUE(camera.at_end());
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  for (std::size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(frames[i].index, i);
    ASSERT_TRUE(frames[i].sensor_stamp_ns.has_value());
    const TimestampNs expected = 1'000 * kNsPerSecond + static_cast<TimestampNs>(i) * (kNsPerSecond / 10);
    EXPECT_NEAR(static_cast<double>(*frames[i].sensor_stamp_ns), static_cast<double>(expected), 1e6);  // 1 ms
    EXPECT_EQ(frames[i].stamp_ns, *frames[i].sensor_stamp_ns);  // sensor_else_receive
    EXPECT_EQ(frames[i].receive_stamp_ns, 5'000 * kNsPerSecond + static_cast<TimestampNs>(i + 1) * kNsPerMs);
    EXPECT_EQ(frames[i].image.cols, kWidth);
    EXPECT_EQ(frames[i].image.rows, kHeight);
    // Blue channel encodes the index (20 per frame): MJPG keeps it within a few levels.
    const cv::Scalar mean = cv::mean(frames[i].image(cv::Rect(kWidth - 40, kHeight - 40, 30, 30)));
    EXPECT_NEAR(mean[0], static_cast<double>(i) * 20.0, 6.0);
  }
  EXPECT_EQ(camera.counters().frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(camera.counters().stamp_backward, 0U);
}

TEST_F(CameraFile, ReceiveStampPolicyUsesTheClock) {
  ManualClock clock(7 * kNsPerSecond);
  CameraConfig config;
  config.source = video_;
  config.stamp_source = StampSource::kReceive;
  Camera camera(config, clock);
  auto f = camera.read();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->stamp_ns, 7 * kNsPerSecond);
  // Without file_start_ns the file's time starts when it was opened.
  ASSERT_TRUE(f->sensor_stamp_ns.has_value());
  EXPECT_NEAR(static_cast<double>(*f->sensor_stamp_ns), 7e9, 1e6);
}

TEST_F(CameraFile, CompressesFramesToDecodableJpeg) {
  ManualClock clock(1);
  CameraConfig config;
  config.source = video_;
  config.frame_id = "camera_rear";
  config.jpeg_quality = 80;
  Camera camera(config, clock);
  auto f = camera.read();
  ASSERT_TRUE(f);
  const auto jpeg = camera.compress(*f);
  ASSERT_TRUE(jpeg) << jpeg.status().to_string();
  EXPECT_EQ(jpeg->format, "jpeg");
  EXPECT_EQ(jpeg->width, static_cast<std::uint32_t>(kWidth));
  EXPECT_EQ(jpeg->height, static_cast<std::uint32_t>(kHeight));
  EXPECT_EQ(jpeg->header.frame_id, "camera_rear");
  EXPECT_EQ(jpeg->header.sensor_stamp_ns, f->stamp_ns);
  EXPECT_EQ(jpeg->header.receive_stamp_ns, f->receive_stamp_ns);
  ASSERT_GT(jpeg->data.size(), 2U);
  EXPECT_EQ(jpeg->data[0], 0xFF);  // JPEG SOI marker
  EXPECT_EQ(jpeg->data[1], 0xD8);
  const cv::Mat back = cv::imdecode(jpeg->data, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.size(), f->image.size());
  EXPECT_LT(cv::norm(back, f->image, cv::NORM_L1) / static_cast<double>(back.total() * 3), 8.0);
}

TEST_F(CameraFile, RecordsVideoWithATimestampSidecar) {
  ManualClock clock(100 * kNsPerSecond);
  CameraConfig config;
  config.source = video_;
  config.file_start_ns = 50 * kNsPerSecond;
  Camera camera(config, clock);
  const std::string recording = (dir_ / "front.avi").string();
  std::vector<CameraFrame> frames;
  {
    VideoRecorder recorder(recording, "MJPG", kFps, cv::Size(kWidth, kHeight));
    for (auto f = camera.read(); f; f = camera.read()) {
      clock.advance_ns(100 * kNsPerMs);
      ASSERT_TRUE(recorder.write(*f));
      frames.push_back(std::move(f).value());
    }
    cv::Mat wrong(10, 10, CV_8UC3);
    CameraFrame bad;
    bad.image = wrong;
    EXPECT_EQ(recorder.write(bad).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(recorder.frames_written(), static_cast<std::uint64_t>(kFrames));
    recorder.close();
  }
  std::ifstream sidecar_in(sidecar_path_for(recording));
  ASSERT_TRUE(sidecar_in) << sidecar_path_for(recording);
  const Sidecar sidecar = read_sidecar(sidecar_in);
  EXPECT_TRUE(sidecar.header_ok);
  EXPECT_EQ(sidecar.rejected_lines, 0U);
  ASSERT_EQ(sidecar.rows.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(sidecar.rows[i].frame_index, i);
    EXPECT_EQ(sidecar.rows[i].sensor_stamp_ns, frames[i].sensor_stamp_ns);
    EXPECT_EQ(sidecar.rows[i].receive_stamp_ns, frames[i].receive_stamp_ns);
  }
  // The recording reads back through the driver with the same frame count.
  CameraConfig again;
  again.source = recording;
  Camera replay(again, clock);
  int n = 0;
  while (replay.read()) ++n;
  EXPECT_EQ(n, kFrames);
}

TEST(Camera, UnopenableSourceIsOneClearError) {
  ManualClock clock;
  CameraConfig config;
  config.source = "/nonexistent/video.avi";
  try {
    Camera camera(config, clock);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "camera '/nonexistent/video.avi': no such video file");
  }
  config.jpeg_quality = 0;
  EXPECT_THROW(Camera(config, clock), ConfigError);
  // A file that exists but is no video.
  const std::string junk = (fs::temp_directory_path() / ("cooptraj_not_video_" + std::to_string(::getpid()))).string();
  std::ofstream(junk) << "not a video";
  config.jpeg_quality = 90;
  config.source = junk;
  EXPECT_THROW(Camera(config, clock), IoError);
  fs::remove(junk);
  EXPECT_THROW(VideoRecorder("/nonexistent/dir/out.avi", "MJPG", 10.0, cv::Size(16, 16)), IoError);
  EXPECT_THROW(VideoRecorder("/tmp/x.avi", "MJPEG", 10.0, cv::Size(16, 16)), ConfigError);
}

TEST(CameraStamping, SelectsAndConvertsStamps) {
  EXPECT_EQ(select_stamp(StampSource::kSensor, std::nullopt, 3), std::nullopt);
  EXPECT_EQ(select_stamp(StampSource::kSensorElseReceive, std::nullopt, 3), 3);
  EXPECT_EQ(select_stamp(StampSource::kReceive, 1, 3), 3);
  EXPECT_EQ(sensor_stamp_from_position(1500.0, 10), 10 + 1'500'000'000);
  EXPECT_EQ(sensor_stamp_from_position(-1.0, 10), std::nullopt);
  EXPECT_EQ(sensor_stamp_from_position(std::nan(""), 10), std::nullopt);
  StampSource s = StampSource::kReceive;
  EXPECT_TRUE(parse_stamp_source("sensor", s));
  EXPECT_EQ(s, StampSource::kSensor);
  EXPECT_FALSE(parse_stamp_source("device", s));
}

TEST(CameraSidecar, RoundTripsAndCountsBadLines) {
  const SidecarRow with{3, 1'000'000'123, 1'000'000'456};
  const SidecarRow without{4, std::nullopt, 7};
  EXPECT_EQ(sidecar_row(with), "3,1000000123,1000000456");
  EXPECT_EQ(sidecar_row(without), "4,,7");
  EXPECT_EQ(*parse_sidecar_row(sidecar_row(with)), with);
  EXPECT_EQ(*parse_sidecar_row(sidecar_row(without)), without);
  EXPECT_FALSE(parse_sidecar_row("1,2"));
  EXPECT_FALSE(parse_sidecar_row("a,2,3"));
  EXPECT_FALSE(parse_sidecar_row("1,2,3,4"));
  std::istringstream in(sidecar_header() + "\n0,1,2\r\nbroken\n1,,3\n");
  const Sidecar s = read_sidecar(in);
  EXPECT_TRUE(s.header_ok);
  EXPECT_EQ(s.rows.size(), 2U);
  EXPECT_EQ(s.rejected_lines, 1U);
}

TEST(CameraConfig, BindsFromYaml) {
  const auto c = config::load_string<CameraConfig>(R"(
camera:
  source: /dev/video2
  frame_id: camera_rear
  width: 1280
  height: 720
  fps: 30
  stamp_source: receive
  jpeg_quality: 75
  record_path: /data/rear.avi
)",
                                                   "edge.yaml", "camera");
  EXPECT_EQ(c.source, "/dev/video2");
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.stamp_source, StampSource::kReceive);
  EXPECT_EQ(c.jpeg_quality, 75);
  EXPECT_THROW((void)config::load_string<CameraConfig>("camera: {jpeg_quality: 101}\n", "e.yaml", "camera"),
               ConfigError);
  EXPECT_THROW((void)config::load_string<CameraConfig>("camera: {stamp_source: device}\n", "e.yaml", "camera"),
               ConfigError);
}

}  // namespace
}  // namespace cooptraj::camera
