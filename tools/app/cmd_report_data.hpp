#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// `fusion_server report-data OUT [--json FILE] [--min-points N] [--gate M]`:
/// reads a demo output folder (OUT/sim/ with manifest.yaml, map, truth tables;
/// OUT/tracks.csv, tracks_refined.csv, detections.csv; OUT/eval/postprocess.json),
/// each optional, and writes what the HTML report shows that needs computing
/// (report_data.hpp) to OUT/eval/report_data.json (or FILE), atomically.
/// The map is loaded in the manifest's map frame. A missing input costs only its
/// section (a note in the JSON); an unreadable one is one error naming it.
app::SubcommandAction add_report_data_command(CLI::App& parent);
}  // namespace cooptraj::fusion
