// edge_agent: an agent's detections, ego state and status over DDS, and its sensor diagnostics.
//   edge_agent [run] -c FILE [--set k=v]...   the agent
//   edge_agent decode-lidar | decode-gnss | decode-can ...   offline decoding through the agent's drivers
//   edge_agent detect --input FILE --out FILE.csv          offline LiDAR object detection
// `edge_agent detect-eval ...` (accuracy against a simulated drive's truth) is served
// by cooptraj-tools, so the agent links neither the simulator nor the evaluation.

#include "cmd_decode_can.hpp"
#include "cmd_decode_gnss.hpp"
#include "cmd_decode_lidar.hpp"
#include "cmd_detect.hpp"
#include "cmd_run.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"

namespace {

using cooptraj::app::HandedOverCommand;
using cooptraj::app::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {
    cooptraj::edge::add_run_command,
    cooptraj::edge::add_decode_lidar_command,
    cooptraj::edge::add_decode_gnss_command,
    cooptraj::edge::add_decode_can_command,
    cooptraj::edge::add_detect_command,
};

constexpr HandedOverCommand kTools[] = {{"detect-eval", "cooptraj-tools"}};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("edge_agent", [&] {
    return cooptraj::app::run_subcommands(argc, argv,
                                          "CoopTraj edge agent: detections, ego state and status of one CAV or RSU over DDS",
                                          cooptraj::edge::add_run_options, kSubcommands, kTools);
  });
}
