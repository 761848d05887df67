// PCL's NDT behind the map builder's types (see scan_matcher.hpp).
#include "cooptraj/hdmap/scan_matcher.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "cooptraj/common/error.hpp"

namespace cooptraj::hdmap {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZI>;

/// `points` moved by -origin (PCL computes in float: coordinates near the origin keep their precision).
Cloud::Ptr to_cloud(std::span<const MapPoint> points, const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) {
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(points.size());
  for (const MapPoint& p : points) {
    pcl::PointXYZI q;
    q.x = static_cast<float>(p.x - origin.x());
    q.y = static_cast<float>(p.y - origin.y());
    q.z = static_cast<float>(p.z - origin.z());
    q.intensity = p.intensity;
    cloud->push_back(q);
  }
  return cloud;
}

Cloud::Ptr voxel_filter(const Cloud::Ptr& cloud, double voxel_m) {
  auto out = std::make_shared<Cloud>();
  pcl::VoxelGrid<pcl::PointXYZI> grid;
  grid.setInputCloud(cloud);
  const auto leaf = static_cast<float>(voxel_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(*out);
  return out;
}

}  // namespace

struct ScanMatcher::Impl {
  pcl::NormalDistributionsTransform<pcl::PointXYZI, pcl::PointXYZI> ndt;
  pcl::NormalDistributionsTransform<pcl::PointXYZI, pcl::PointXYZI> coarse;  ///< coarse_resolution_m
  Cloud::Ptr target;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< the target's points are stored relative to it
  bool coarse_ready = false;                          ///< `coarse` has the current target
};

ScanMatcher::ScanMatcher(const ScanMatcherConfig& config) : config_(config), impl_(std::make_unique<Impl>()) {
  if (!(config.resolution_m > 0) || !(config.coarse_resolution_m >= config.resolution_m) || !(config.step_size_m > 0) || !(config.epsilon > 0) || config.max_iterations < 1 ||
      !(config.source_voxel_m > 0) || !(config.target_voxel_m > 0)) {
    throw ConfigError("scan matcher: resolution_m, step_size_m, epsilon, source_voxel_m and target_voxel_m must be > 0, "
                      "coarse_resolution_m >= resolution_m and max_iterations >= 1");
  }
  impl_->ndt.setResolution(static_cast<float>(config.resolution_m));
  impl_->ndt.setStepSize(config.step_size_m);
  impl_->ndt.setTransformationEpsilon(config.epsilon);
  impl_->ndt.setMaximumIterations(config.max_iterations);
  // NDT searches its own voxel grid; the k-d tree PCL's Registration builds over every new target only serves
  // getFitnessScore, which the builder does not use: an empty tree, never rebuilt, saves that build per keyframe.
  impl_->ndt.setSearchMethodTarget(std::make_shared<pcl::search::KdTree<pcl::PointXYZI>>(), true);
  impl_->coarse.setSearchMethodTarget(std::make_shared<pcl::search::KdTree<pcl::PointXYZI>>(), true);
  impl_->coarse.setResolution(static_cast<float>(config.coarse_resolution_m));
  impl_->coarse.setStepSize(config.step_size_m * config.coarse_resolution_m / config.resolution_m);
  impl_->coarse.setTransformationEpsilon(config.epsilon);
  impl_->coarse.setMaximumIterations(config.max_iterations);
}

ScanMatcher::~ScanMatcher() = default;

void ScanMatcher::set_target(std::span<const MapPoint> points) {
  impl_->origin = points.empty() ? Eigen::Vector3d::Zero()
                                 : Eigen::Vector3d(std::round(points.front().x), std::round(points.front().y),
                                                   std::round(points.front().z));
  impl_->target = voxel_filter(to_cloud(points, impl_->origin), config_.target_voxel_m);
  if (impl_->target->empty()) {
    impl_->target.reset();
    return;
  }
  impl_->ndt.setInputTarget(impl_->target);
  impl_->coarse_ready = false;  // built when first needed
}

bool ScanMatcher::has_target() const noexcept { return impl_->target != nullptr; }

std::size_t ScanMatcher::target_points() const noexcept { return impl_->target ? impl_->target->size() : 0; }

ScanMatch ScanMatcher::align(std::span<const MapPoint> scan, const Pose& guess, bool coarse_first) {
  ScanMatch m;
  m.T_map_sensor = guess;
  if (!impl_->target) return m;
  const Cloud::Ptr source = voxel_filter(to_cloud(scan), config_.source_voxel_m);
  m.source_points = source->size();
  if (source->size() < config_.min_source_points) return m;
  impl_->ndt.setInputSource(source);
  Cloud aligned;
  const Eigen::Translation3d to_local(-impl_->origin);
  Eigen::Matrix4f start = (to_local * guess).matrix().cast<float>();
  if (coarse_first) {
    if (!impl_->coarse_ready) {
      impl_->coarse.setInputTarget(impl_->target);
      impl_->coarse_ready = true;
    }
    impl_->coarse.setInputSource(source);
    impl_->coarse.align(aligned, start);
    if (impl_->coarse.hasConverged()) start = impl_->coarse.getFinalTransformation();
  }
  impl_->ndt.align(aligned, start);
  m.converged = impl_->ndt.hasConverged();
  m.iterations = impl_->ndt.getFinalNumIteration();
  m.likelihood = impl_->ndt.getTransformationLikelihood();
  Pose result = Pose::Identity();
  result.matrix() = impl_->ndt.getFinalTransformation().cast<double>();
  // Float arithmetic leaves the rotation slightly non-orthonormal: project it back.
  const Eigen::Quaterniond q(result.linear());
  result.linear() = q.normalized().toRotationMatrix();
  m.T_map_sensor = Eigen::Translation3d(impl_->origin) * result;
  return m;
}

std::vector<MapPoint> ScanMatcher::downsample(std::span<const MapPoint> points, double voxel_m) {
  const Cloud::Ptr filtered = voxel_filter(to_cloud(points), voxel_m);
  std::vector<MapPoint> out;
  out.reserve(filtered->size());
  for (const pcl::PointXYZI& p : *filtered) out.push_back({p.x, p.y, p.z, p.intensity});
  return out;
}

}  // namespace cooptraj::hdmap
