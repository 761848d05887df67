#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::edge {
/// `edge_agent detect-eval --sim DIR --agent ID --detections FILE.csv`:
/// accuracy of `edge_agent detect` output against a cooptraj-sim run's ground
/// truth, by range bin (recall, precision, centre / heading / size errors).
app::SubcommandAction add_detect_eval_command(CLI::App& parent);
}  // namespace cooptraj::edge
