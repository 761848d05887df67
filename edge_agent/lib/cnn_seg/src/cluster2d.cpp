#include "cooptraj/cnn_seg/cluster2d.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::cnn_seg {

namespace {

// Per-candidate accumulators.
struct Candidate {
  std::uint32_t cells = 0;
  double confidence_sum = 0.0;
  double height_sum = 0.0;
  std::vector<double> class_sum;
  float score = 0.0F;
  float height_m = 0.0F;
  ObjectClass label = ObjectClass::kUnknown;
  std::vector<std::uint32_t> points;
};

// Rounded, clamped target index along one axis; a non-finite offset points at itself.
int target(int index, float offset_m, float inv_cell_m, int size) noexcept {
  if (!std::isfinite(offset_m)) return index;
  const double t = std::round(static_cast<double>(index) + static_cast<double>(offset_m) * inv_cell_m);
  return static_cast<int>(std::clamp(t, 0.0, static_cast<double>(size - 1)));
}

}  // namespace

config::Problems problems(const ClusterConfig& c) {
  config::Problems out;
  const auto unit = [&](float v, const char* key) {
    config::require(out, std::isfinite(v) && v >= 0.0F && v <= 1.0F, key,
                    "must be in [0, 1] (got " + std::to_string(v) + ")");
  };
  unit(c.objectness_threshold, "objectness_threshold");
  unit(c.confidence_threshold, "confidence_threshold");
  config::require(out, std::isfinite(c.height_threshold_m), "height_threshold_m", "must be finite");
  config::require(out, c.min_points >= 1 && c.min_points <= 1'000'000, "min_points",
                  "must be in [1, 1000000] (got " + std::to_string(c.min_points) + ")");
  return out;
}

CellClusterer::CellClusterer(const ClusterConfig& config, const FeatureMapConfig& grid)
    : config_(config), grid_(grid) {
  config::throw_if_problems("cnn_seg", problems(config));
}

std::uint32_t CellClusterer::find(std::uint32_t cell) noexcept {
  std::uint32_t root = cell;
  while (parent_[root] != root) root = parent_[root];
  while (parent_[cell] != root) {  // path compression
    const std::uint32_t next = parent_[cell];
    parent_[cell] = root;
    cell = next;
  }
  return root;
}

Status CellClusterer::cluster(const CnnOutputs& outputs, const FeatureMap& features,
                              std::span<const lidar::LidarPoint> points, std::vector<CnnCluster>& clusters,
                              ClusterStats* stats) {
  clusters.clear();
  ClusterStats local;
  ClusterStats& st = stats != nullptr ? *stats : local;
  st = ClusterStats{};

  const int rows = features.rows;
  const int cols = features.cols;
  const std::size_t cells = static_cast<std::size_t>(std::max(rows, 0)) * static_cast<std::size_t>(std::max(cols, 0));
  const std::size_t classes = static_cast<std::size_t>(std::max(outputs.num_classes, 0));
  if (rows != grid_.rows() || cols != grid_.cols() || outputs.rows != rows || outputs.cols != cols) {
    return {StatusCode::kInvalidArgument, "network outputs are " + std::to_string(outputs.rows) + " x " +
                                              std::to_string(outputs.cols) + ", feature map " +
                                              std::to_string(rows) + " x " + std::to_string(cols) + ", grid " +
                                              std::to_string(grid_.rows()) + " x " + std::to_string(grid_.cols())};
  }
  if (outputs.offset_m.size() != 2 * cells || outputs.objectness.size() != cells ||
      outputs.confidence.size() != cells || outputs.height_m.size() != cells ||
      outputs.class_prob.size() != classes * cells) {
    return {StatusCode::kInvalidArgument, "network output planes do not match the grid"};
  }
  if (features.point_cell.size() != points.size() || features.cell_points.size() != cells) {
    return {StatusCode::kInvalidArgument, "feature map was built from " + std::to_string(features.point_cell.size()) +
                                              " points, got " + std::to_string(points.size())};
  }

  parent_.resize(cells);
  centre_.resize(cells);
  state_.assign(cells, 0);
  is_object_.assign(cells, 0);
  is_centre_.assign(cells, 0);
  cluster_of_cell_.assign(cells, -1);
  id_of_root_.assign(cells, -1);

  // The network's offsets are in metres; Apollo scales them by 1 / cell size.
  const float inv_row = 1.0F / grid_.row_size_m();
  const float inv_col = 1.0F / grid_.col_size_m();
  const float* off_row = outputs.offset_m.data();
  const float* off_col = outputs.offset_m.data() + cells;

  // 1-2. Object cells and centre pointers.
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const auto c = static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col);
      parent_[c] = static_cast<std::uint32_t>(c);
      const bool candidate_cell = config_.use_all_cells || features.cell_points[c] > 0U;
      if (candidate_cell && outputs.objectness[c] >= config_.objectness_threshold) {
        is_object_[c] = 1;
        ++st.object_cells;
      }
      const int cr = target(row, off_row[c], inv_row, rows);
      const int cc = target(col, off_col[c], inv_col, cols);
      centre_[c] = static_cast<std::uint32_t>(cr * cols + cc);
    }
  }

  // 3. Follow each object cell's chain of centre pointers.
  for (std::size_t c = 0; c < cells; ++c) {
    if (is_object_[c] == 0 || state_[c] != 0) continue;
    chain_.clear();
    auto x = static_cast<std::uint32_t>(c);
    while (state_[x] == 0) {
      chain_.push_back(x);
      state_[x] = 2;
      x = centre_[x];
    }
    if (state_[x] == 2) {
      // The chain closed a loop on itself: the loop cells are centres.
      for (auto it = chain_.rbegin(); it != chain_.rend() && *it != x; ++it) is_centre_[*it] = 1;
      is_centre_[x] = 1;
    }
    const std::uint32_t root = find(x);
    for (const std::uint32_t y : chain_) {
      state_[y] = 1;
      parent_[y] = root;
    }
  }

  // 4. Unite 4-neighbouring centres.
  for (int row = 0; row < rows; ++row) {
    for (int col = 0; col < cols; ++col) {
      const auto c = static_cast<std::uint32_t>(row * cols + col);
      if (is_centre_[c] == 0) continue;
      const auto unite_with = [&](int r2, int c2) {
        if (r2 < 0 || r2 >= rows || c2 < 0 || c2 >= cols) return;
        const auto n = static_cast<std::uint32_t>(r2 * cols + c2);
        if (is_centre_[n] == 0) return;
        const std::uint32_t a = find(c);
        const std::uint32_t b = find(n);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b);
      };
      unite_with(row + 1, col);
      unite_with(row, col + 1);
    }
  }

  // 5. Candidates in row-major order of their first object cell.
  std::vector<Candidate> candidates;
  const float* class_prob = outputs.class_prob.data();
  for (std::size_t c = 0; c < cells; ++c) {
    if (is_object_[c] == 0) continue;
    const std::uint32_t root = find(static_cast<std::uint32_t>(c));
    if (id_of_root_[root] < 0) {
      id_of_root_[root] = static_cast<std::int32_t>(candidates.size());
      candidates.emplace_back();
      candidates.back().class_sum.assign(classes, 0.0);
    }
    const std::int32_t id = id_of_root_[root];
    cluster_of_cell_[c] = id;
    Candidate& k = candidates[static_cast<std::size_t>(id)];
    ++k.cells;
    k.confidence_sum += outputs.confidence[c];
    k.height_sum += outputs.height_m[c];
    for (std::size_t j = 0; j < classes; ++j) k.class_sum[j] += class_prob[j * cells + c];
  }
  st.candidates = candidates.size();
  for (Candidate& k : candidates) {
    k.score = static_cast<float>(k.confidence_sum / k.cells);
    k.height_m = static_cast<float>(k.height_sum / k.cells);
    std::size_t best = 0;
    for (std::size_t j = 1; j < classes; ++j) {
      if (k.class_sum[j] > k.class_sum[best]) best = j;  // first of equals wins, as Apollo
    }
    k.label = best < config_.class_labels.size() ? config_.class_labels[best] : ObjectClass::kUnknown;
  }

  // 6. Points back into their cells' candidates, with the height filter.
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::int32_t cell = features.point_cell[i];
    if (cell < 0 || static_cast<std::size_t>(cell) >= cells) continue;
    const std::int32_t id = cluster_of_cell_[static_cast<std::size_t>(cell)];
    if (id < 0) continue;
    Candidate& k = candidates[static_cast<std::size_t>(id)];
    if (!(k.score >= config_.confidence_threshold)) continue;
    if (config_.height_threshold_m >= 0.0F && !(points[i].z_m <= k.height_m + config_.height_threshold_m)) {
      ++st.points_above_height;
      continue;
    }
    k.points.push_back(static_cast<std::uint32_t>(i));
  }
  for (Candidate& k : candidates) {
    if (!(k.score >= config_.confidence_threshold)) {
      ++st.dropped_low_score;
      continue;
    }
    if (k.points.size() < config_.min_points || k.points.empty()) {
      ++st.dropped_few_points;
      continue;
    }
    clusters.push_back(CnnCluster{std::move(k.points), k.score, k.label});
  }
  st.clusters = clusters.size();
  return Status::ok();
}

}  // namespace cooptraj::cnn_seg
