#include "road_frame_loader.hpp"

#include <cmath>

#include "cooptraj/common/error.hpp"
#include "cooptraj/worldmodel/map_file.hpp"
#include "cooptraj/worldmodel/world_model.hpp"

namespace cooptraj::fusion {
namespace {

/// Post-processing's road frame over the world model.
class WorldModelRoadFrame final : public postprocess::RoadFrame {
 public:
  explicit WorldModelRoadFrame(worldmodel::WorldModel model) : model_(std::move(model)) {}

  [[nodiscard]] std::optional<postprocess::FrenetSample> to_frenet(double x_m, double y_m,
                                                                   double heading_rad) const override {
    const worldmodel::LaneQuery q = model_.query(x_m, y_m, heading_rad);
    if (q.lanelet_id == worldmodel::kInvalidId || !std::isfinite(q.s_m) || !std::isfinite(q.d_m)) return std::nullopt;
    postprocess::FrenetSample f;
    f.s_m = q.s_m;
    f.d_m = q.d_m;
    f.road_heading_rad = q.lanelet_heading_rad;
    f.lanelet_id = q.lanelet_id;
    f.lane_id = q.lane_id;
    f.total_lanes = q.total_lanes;
    return f;
  }

 private:
  worldmodel::WorldModel model_;
};

}  // namespace

std::unique_ptr<postprocess::RoadFrame> load_road_frame(const std::filesystem::path& map,
                                                        const std::optional<geodesy::MapFrameConfig>& frame) {
  worldmodel::MapFileOptions options;
  options.frame = frame;
  worldmodel::MapFile loaded = worldmodel::load_map_file(map, options);
  return std::make_unique<WorldModelRoadFrame>(worldmodel::WorldModel(std::move(loaded.map)));
}

}  // namespace cooptraj::fusion
