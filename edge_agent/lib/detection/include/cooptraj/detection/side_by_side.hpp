#pragma once
// People standing side by side: one cluster that is two persons.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "cooptraj/detection/types.hpp"
#include "cooptraj/lidar/point_cloud.hpp"

namespace cooptraj::detection {

/// The shape of a cluster that may be two people side by side.
struct SideBySideConfig {
  double min_length_m = 0.8;   ///< footprint's long side at least (less: one person)
  double max_length_m = 2.6;   ///< ... at most (two people of pedestrian size and the space between)
  double max_depth_m = 1.0;    ///< footprint's short side at most (one person deep)
  double min_height_m = 1.2;   ///< each side's top above the ground at least (a person)
  double max_height_m = 2.2;   ///< the cluster's top above the ground at most
  double min_side_m = 0.3;     ///< each side of the cut at least this wide along the long side
  double window_m = 0.2;       ///< returns are counted in windows of this width along the long side
  double valley_ratio = 0.35;  ///< the cut's window holds at most this share of each side's fullest window
  double head_drop_m = 0.25;   ///< the cut's top lies this far below both sides' tops at least
  std::size_t min_side_points = 4;  ///< returns on each side at least
  /// Each side's fullest window holds at least this many returns: the returns
  /// of a window vary by chance (roughly Poisson), and a window expecting 10
  /// holds 3 or fewer about 1 % of the time, one expecting 6 holds 2 or fewer
  /// about 6 % of the time, so a sparser cluster's valley says nothing.
  std::size_t min_window_points = 10;
};

/// Where to cut: the points whose position along (cos heading, sin heading)
/// is above `u` form the second person.
struct SideBySideCut {
  double heading = 0;  ///< direction of the footprint's long side [rad]
  double u = 0;        ///< position of the cut along it [m]
};

/// The cut between two people standing side by side, or nullopt.
///
/// Two people a shoulder apart merge into one cluster as wide as a car's
/// rear and one person deep, then are boxed as a car. Along the footprint's
/// long side their returns show two full columns with a thin one between
/// (an arm or nothing), and the tops are two heads with the shoulders and
/// arms lower between them. The rear of a car is as full in the middle as
/// at its sides and highest in the middle (the roof), and a single person is
/// highest at the head, so neither is cut. The cut is the window of fewest
/// returns that holds at most `valley_ratio` of each side's fullest window
/// and whose top is `head_drop_m` (and 1.5 beam spacings at the cluster's
/// range) below both sides' tops, each side a person's height and at least
/// `min_side_m` wide.
class SideBySide {
 public:
  std::optional<SideBySideCut> cut(const lidar::PointCloud& cloud, std::span<const std::uint32_t> cluster,
                                   double ground_z_m, const SideBySideConfig& config);

 private:
  struct Sample {
    double u;  // along the long side [m]
    double h;  // above the ground [m]
  };
  std::vector<Point2> points_;   // the cluster on the ground plane
  std::vector<Sample> samples_;  // sorted by u
  std::vector<double> heights_, steps_;
  std::vector<std::size_t> counts_, window_, fullest_left_, fullest_right_, points_left_;  // per bin / window
  std::vector<double> tops_, top_left_, top_right_;
};

}  // namespace cooptraj::detection
