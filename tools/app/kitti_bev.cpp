#include "kitti_bev.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <vector>

#include "cooptraj/common/error.hpp"
#include "cooptraj/common/oriented_box.hpp"

namespace cooptraj::tools {
namespace {

constexpr double kPxPerM = 10.0;
constexpr double kAheadM = 60.0, kBehindM = 10.0, kHalfWidthM = 35.0;

cv::Point to_px(double x, double y) {
  return {static_cast<int>(std::lround((kHalfWidthM - y) * kPxPerM)),
          static_cast<int>(std::lround((kAheadM - x) * kPxPerM))};
}

void draw_box(cv::Mat& img, const OrientedBox2D& b, const cv::Scalar& colour, int thickness) {
  std::vector<cv::Point> pts;
  for (const auto& c : corners(b)) pts.push_back(to_px(c.x(), c.y()));
  cv::polylines(img, pts, true, colour, thickness, cv::LINE_AA);
  // The heading: a tick from the centre to the front face.
  const double fx = b.cx + 0.5 * b.length * std::cos(b.yaw), fy = b.cy + 0.5 * b.length * std::sin(b.yaw);
  cv::line(img, to_px(b.cx, b.cy), to_px(fx, fy), colour, 1, cv::LINE_AA);
}

cv::Scalar label_colour(metrics::KittiOutcome o) {
  switch (o) {
    case metrics::KittiOutcome::kFound: return {0, 200, 0};
    case metrics::KittiOutcome::kMissed: return {0, 0, 255};
    case metrics::KittiOutcome::kIgnored: return {0, 140, 255};
    default: return {120, 120, 120};
  }
}

cv::Scalar detection_colour(metrics::KittiOutcome o) {
  switch (o) {
    case metrics::KittiOutcome::kFound: return {255, 255, 0};
    case metrics::KittiOutcome::kFalse: return {255, 0, 255};
    case metrics::KittiOutcome::kIgnored: return {0, 230, 230};
    default: return {200, 80, 0};
  }
}

}  // namespace

void write_kitti_bev(const std::filesystem::path& png, const metrics::KittiDetectionFrame& frame,
                     const metrics::KittiFrameReport& report, const metrics::KittiDetectionEvalConfig& config) {
  const int w = static_cast<int>(2 * kHalfWidthM * kPxPerM), h = static_cast<int>((kAheadM + kBehindM) * kPxPerM);
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(20, 20, 20));
  for (int r = 10; r <= 60; r += 10) {
    cv::circle(img, to_px(0, 0), static_cast<int>(r * kPxPerM), cv::Scalar(60, 60, 60), 1);
  }
  cv::circle(img, to_px(0, 0), static_cast<int>(config.max_range_m * kPxPerM), cv::Scalar(90, 90, 90), 1);
  for (const auto& p : frame.points) {
    const cv::Point q = to_px(p.x(), p.y());
    if (q.x < 0 || q.y < 0 || q.x >= w || q.y >= h) continue;
    const double z = std::clamp((p.z() + 2.0) / 3.0, 0.0, 1.0);  // -2 .. 1 m in the LiDAR frame
    const auto v = static_cast<unsigned char>(70 + 185 * z);
    img.at<cv::Vec3b>(q) = cv::Vec3b(v, v, v);
  }
  // The view of image 2: the rays through its left and right edges.
  if (frame.calib.has_p2) {
    const Eigen::Affine3d T_velo_rect = frame.calib.T_rect_velo().inverse();
    const Eigen::Matrix3d K = frame.calib.P2.leftCols<3>();
    for (const double u : {0.0, static_cast<double>(config.image_width_px)}) {
      const Eigen::Vector3d ray = K.inverse() * Eigen::Vector3d(u, config.image_height_px / 2.0, 1.0);
      const Eigen::Vector3d a = T_velo_rect * Eigen::Vector3d::Zero();
      const Eigen::Vector3d b = T_velo_rect * (ray.normalized() * 80.0);
      cv::line(img, to_px(a.x(), a.y()), to_px(b.x(), b.y()), cv::Scalar(110, 70, 70), 1, cv::LINE_AA);
    }
  }
  for (std::size_t i = 0; i < frame.labels.size(); ++i) {
    const auto& o = frame.labels[i];
    if (o.type == "DontCare") continue;
    const auto v = tracking::kitti::to_vehicle({o.x, o.y, o.z, o.h, o.w, o.l, o.rotation_y}, frame.calib);
    const auto outcome = i < report.labels.size() ? report.labels[i] : metrics::KittiOutcome::kNotScored;
    draw_box(img, {v.x, v.y, v.length, v.width, v.yaw}, label_colour(outcome),
             outcome == metrics::KittiOutcome::kMissed ? 2 : 1);
  }
  for (std::size_t i = 0; i < frame.detections.size(); ++i) {
    const auto& d = frame.detections[i];
    const auto outcome = i < report.detections.size() ? report.detections[i] : metrics::KittiOutcome::kNotScored;
    draw_box(img, {d.x_m, d.y_m, d.length_m, d.width_m, d.yaw_rad}, detection_colour(outcome), 1);
  }
  cv::putText(img, frame.name, {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(img, "labels: found / missed / ignored   detections: found / false / ignored / unknown", {10, h - 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(220, 220, 220), 1, cv::LINE_AA);
  if (!cv::imwrite(png.string(), img)) throw IoError(std::filesystem::absolute(png).string() + ": cannot write the PNG");
}

}  // namespace cooptraj::tools
