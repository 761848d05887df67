#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// `fusion_server track-kitti --detections DIR --out DIR [--config FILE] [--calib DIR]`:
/// runs the tracker on AB3DMOT PointRCNN detection files (one per sequence)
/// and writes one KITTI tracking result file per sequence.
app::SubcommandAction add_track_kitti_command(CLI::App& parent);
}  // namespace cooptraj::fusion
