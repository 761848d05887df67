#pragma once
#include "subcommand.hpp"

namespace cooptraj::fusion {
/// `fusion_server track-kitti --detections DIR --out DIR [--config FILE] [--calib DIR]`:
/// runs the tracker on AB3DMOT PointRCNN detection files (one per sequence)
/// and writes one KITTI tracking result file per sequence.
SubcommandAction add_track_kitti_command(CLI::App& parent);
}  // namespace cooptraj::fusion
