#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::edge {
/// `edge_agent detect-eval --sim DIR --agent ID --detections FILE.csv`:
/// accuracy of `edge_agent detect` output against a cooptraj-sim run's ground
/// truth, by range bin (recall, precision, centre / heading / size errors);
/// `detect-eval --kitti --labels DIR --calib DIR --velodyne DIR --detections DIR`:
/// against KITTI object labels (metrics::evaluate_kitti_detections).
app::SubcommandAction add_detect_eval_command(CLI::App& parent);
}  // namespace cooptraj::edge
