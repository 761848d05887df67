#pragma once
/// @file kitti.hpp
/// KITTI tracking formats for running the tracker on the KITTI benchmark:
/// AB3DMOT PointRCNN detection files, calibration files, camera <-> vehicle
/// (Velodyne) conversions and KITTI tracking result lines. Parsing reads
/// std::istream (no files here); bad lines are skipped and counted.
///
/// KITTI camera coordinates (rectified camera 0): x right, y down, z forward;
/// a box's (x, y, z) is its BOTTOM centre and rotation_y turns about camera y
/// (0 = length axis along camera +x). Vehicle frame = Velodyne: x forward,
/// y left, z up; a tracking Detection's (x, y, z) is the box CENTRE.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/common/status.hpp"
#include "cooptraj/tracking/tracker.hpp"
#include "cooptraj/tracking/types.hpp"

namespace cooptraj::tracking::kitti {

/// The transforms of one KITTI sequence.
struct Calibration {
  Eigen::Matrix3d R0_rect = Eigen::Matrix3d::Identity();  ///< rectifying rotation of camera 0
  Eigen::Matrix<double, 3, 4> Tr_velo_to_cam = Eigen::Matrix<double, 3, 4>::Zero();  ///< velo -> camera 0 (unrectified)
  Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();  ///< rectified cam -> image 2 [px]
  bool has_p2 = false;
  /// Rectified camera from velodyne: X_rect = T_rect_velo * X_velo.
  [[nodiscard]] Eigen::Affine3d T_rect_velo() const;
};

/// The tracker configuration tuned on the KITTI tracking development
/// sequences (PointRCNN Car detections at 10 Hz, boxes in the moving ego
/// vehicle's Velodyne frame); deploy/config/tracker_kitti.yaml holds the same
/// values. Differences from the server defaults: centre-distance gate 3 m,
/// trusted detector positions (0.15 m) with agile relative motion (the ego
/// vehicle moves; 16 m^2/s^3), confirmation in the first 3 frames, 500 ms
/// coasting, 200 ms for tentative tracks, no velocity-based heading flip
/// (relative velocities), the track score = the latest detection score.
[[nodiscard]] TrackerConfig tuned_tracker_config();

/// Parses a calibration file (lines "KEY: v1 v2 ...", also the tracking
/// spelling "R_rect" / "Tr_velo_cam" without colons). Needs R0_rect and
/// Tr_velo_to_cam; kInvalidArgument names the missing or malformed key.
[[nodiscard]] Result<Calibration> parse_calibration(std::istream& in);

/// One PointRCNN detection line of the AB3DMOT files:
/// frame,type,x1,y1,x2,y2,score,h,w,l,x,y,z,rot_y,alpha (camera coordinates).
struct PointRcnnDetection {
  int frame = 0;
  int type = 2;                         ///< 1 Pedestrian, 2 Car, 3 Cyclist
  double x1 = 0, y1 = 0, x2 = 0, y2 = 0;  ///< 2D box in image 2 [px]
  double score = 0;                     ///< raw logit of the detector
  double h = 0, w = 0, l = 0;           ///< [m]
  double x = 0, y = 0, z = 0;           ///< bottom centre, rectified camera [m]
  double rotation_y = 0;                ///< [rad]
  double alpha = 0;                     ///< observation angle [rad]
};

/// Parses one line; kInvalidArgument for a wrong field count, a non-number,
/// a non-finite value or a negative frame.
[[nodiscard]] Result<PointRcnnDetection> parse_pointrcnn_line(std::string_view line);

/// Every detection of one file plus what was skipped.
struct PointRcnnFile {
  std::vector<PointRcnnDetection> detections;  ///< in file order
  std::size_t lines = 0;                        ///< non-empty lines read
  std::size_t bad_lines = 0;                    ///< skipped lines
  std::vector<std::string> errors;              ///< "line N: why" for the first few bad lines
};

/// Reads a whole PointRCNN detection stream; never throws on content.
[[nodiscard]] PointRcnnFile parse_pointrcnn(std::istream& in, std::size_t max_errors = 10);

/// KITTI class name of a PointRCNN type ("Car" for 2, "Pedestrian" 1, "Cyclist" 3, else "DontCare").
[[nodiscard]] const char* type_name(int type) noexcept;

/// A box in KITTI camera conventions.
struct CameraBox {
  double x = 0, y = 0, z = 0;  ///< bottom centre, rectified camera [m]
  double h = 0, w = 0, l = 0;  ///< [m]
  double rotation_y = 0;       ///< [rad], (-pi, pi]
};

/// Camera box -> vehicle-frame detection (centre, yaw about velo z, sizes).
/// `score` and class are the caller's; fields other than the box are left default.
[[nodiscard]] Detection to_vehicle(const CameraBox& box, const Calibration& calib);
/// Vehicle-frame box (centre x, y, z, l, w, h, yaw) -> camera box.
[[nodiscard]] CameraBox to_camera(double x, double y, double z, double length, double width, double height,
                                  double yaw, const Calibration& calib);

/// alpha = rotation_y - atan2(x, z), wrapped to (-pi, pi].
[[nodiscard]] double observation_angle(const CameraBox& box);

/// 2D box [px] of the 3D box's corners projected with P2 (x1 y1 x2 y2);
/// false when there is no P2 or a corner is behind the camera.
[[nodiscard]] bool project_to_image(const CameraBox& box, const Calibration& calib, Eigen::Vector4d& bbox);

/// One KITTI tracking result line (no newline): "frame track_id type
/// truncated occluded alpha x1 y1 x2 y2 h w l x y z rotation_y score".
[[nodiscard]] std::string format_result_line(int frame, std::uint64_t track_id, std::string_view type,
                                             double alpha, const Eigen::Vector4d& bbox, const CameraBox& box,
                                             double score);

}  // namespace cooptraj::tracking::kitti
