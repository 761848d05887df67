// cooptraj-tools: the offline programs, one binary with subcommands. fusion_server
// and edge_agent hand these subcommands over to it (`fusion_server batch ...`).
//   batch              DDS recordings and agents' raw sensor recordings through the fusion engine, no DDS
//   compare            two tables row by row
//   postprocess        refine a table (Kalman + chi-square, ID-switch linking, reconstruction)
//   postprocess-eval   post-processing against a synthetic ground truth
//   eval               tracks against ground truth (CLEAR MOT, HOTA, RMSE; KITTI)
//   track-kitti        the tracker on KITTI tracking detections
//   frenet             lanelet, lane and Frenet coordinates of points on a Lanelet2 or OpenDRIVE map
//   map convert        OpenDRIVE (.xodr) -> Lanelet2 OSM
//   map eval           a point-cloud map build against its cooptraj-sim drive's truth
//   export             the output table as NGSIM or highD files with car-following pairs
//   detect-eval        `edge_agent detect` output against a cooptraj-sim drive's truth
//   report-data        what the demo's HTML report shows, computed, as JSON

#include "cmd_batch.hpp"
#include "cmd_compare.hpp"
#include "cmd_detect_eval.hpp"
#include "cmd_eval.hpp"
#include "cmd_export.hpp"
#include "cmd_frenet.hpp"
#include "cmd_map.hpp"
#include "cmd_postprocess.hpp"
#include "cmd_postprocess_eval.hpp"
#include "cmd_report_data.hpp"
#include "cmd_track_kitti.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"

namespace {

using cooptraj::app::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {
    cooptraj::fusion::add_batch_command,
    cooptraj::fusion::add_compare_command,
    cooptraj::fusion::add_postprocess_command,
    cooptraj::fusion::add_postprocess_eval_command,
    cooptraj::fusion::add_eval_command,
    cooptraj::fusion::add_track_kitti_command,
    cooptraj::fusion::add_frenet_command,
    cooptraj::fusion::add_map_command,
    cooptraj::fusion::add_export_command,
    cooptraj::edge::add_detect_eval_command,
    cooptraj::fusion::add_report_data_command,
};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("cooptraj-tools", [&] {
    return cooptraj::app::run_subcommands(argc, argv, "CoopTraj offline tools (also reached as fusion_server / edge_agent subcommands)",
                                          nullptr, kSubcommands);
  });
}
