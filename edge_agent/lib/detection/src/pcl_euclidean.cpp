// The reference clustering backend over PCL. The only translation unit of the
// library that includes PCL headers (they are slow to compile).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <limits>

#include "cooptraj/common/error.hpp"
#include "cooptraj/detection/clustering.hpp"

namespace cooptraj::detection {

struct PclEuclideanClusterer::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree{new pcl::search::KdTree<pcl::PointXYZ>};
  std::vector<pcl::PointIndices> found;
};

PclEuclideanClusterer::PclEuclideanClusterer(const ClusterConfig& config)
    : config_(config), impl_(std::make_unique<Impl>()) {
  if (!(config_.pcl_tolerance_m > 0)) throw ConfigError("PCL clustering: pcl_tolerance_m must be > 0");
}

PclEuclideanClusterer::~PclEuclideanClusterer() = default;

void PclEuclideanClusterer::cluster(const lidar::PointCloud& cloud, std::span<const std::uint32_t> indices,
                                    std::vector<Cluster>& clusters) {
  clusters.clear();
  if (indices.empty()) return;
  auto& pc = *impl_->cloud;
  pc.clear();
  pc.reserve(indices.size());
  for (const auto i : indices) {
    const auto& p = cloud.points[i];
    pc.push_back(pcl::PointXYZ(p.x_m, p.y_m, p.z_m));
  }
  impl_->tree->setInputCloud(impl_->cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(config_.pcl_tolerance_m);
  ec.setMinClusterSize(1);  // sizes are checked by the caller, as for the grid backend
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(impl_->tree);
  ec.setInputCloud(impl_->cloud);
  impl_->found.clear();
  ec.extract(impl_->found);
  clusters.resize(impl_->found.size());
  for (std::size_t c = 0; c < impl_->found.size(); ++c) {
    auto& out = clusters[c];
    out.reserve(impl_->found[c].indices.size());
    for (const int k : impl_->found[c].indices) out.push_back(indices[static_cast<std::size_t>(k)]);
  }
}

}  // namespace cooptraj::detection
