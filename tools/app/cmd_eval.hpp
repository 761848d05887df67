#pragma once
/// @file cmd_eval.hpp
/// `fusion_server eval`: the evaluation tool.
///   fusion_server eval --truth GT.csv --tracks TRACKS.csv [--max-range M] [--out FILE.json]
///   fusion_server eval --kitti --labels DIR --results DIR [--out FILE.json]
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// The `eval` subcommand: CLEAR MOT, HOTA and RMSE of an output table against
/// the simulator's ground truth, or the KITTI tracking protocol (AB3DMOT's
/// evaluation, sAMOTA). Prints a table and writes JSON; the action returns 0
/// on success and throws cooptraj::IoError / ConfigError on unusable input.
app::SubcommandAction add_eval_command(CLI::App& parent);
}  // namespace cooptraj::fusion
