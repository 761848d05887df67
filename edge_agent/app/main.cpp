// edge_agent: an agent's detections, ego state and status over DDS, and its offline tools.
//   edge_agent [run] -c FILE [--set k=v]...   the agent
//   edge_agent decode-lidar | decode-gnss | decode-can ...   offline decoding tools
//   edge_agent detect --input FILE --out FILE.csv          offline LiDAR object detection
//   edge_agent detect-eval --sim DIR --agent ID --detections FILE.csv   its accuracy on a simulated drive

#include "cmd_decode_can.hpp"
#include "cmd_decode_gnss.hpp"
#include "cmd_decode_lidar.hpp"
#include "cmd_detect.hpp"
#include "cmd_detect_eval.hpp"
#include "cmd_run.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"

namespace {

using cooptraj::edge::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {
    cooptraj::edge::add_run_command,
    cooptraj::edge::add_decode_lidar_command,
    cooptraj::edge::add_decode_gnss_command,
    cooptraj::edge::add_decode_can_command,
    cooptraj::edge::add_detect_command,
    cooptraj::edge::add_detect_eval_command,
};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("edge_agent", [&] {
    return cooptraj::app::run_subcommands(argc, argv,
                                          "CoopTraj edge agent: detections, ego state and status of one CAV or RSU over DDS",
                                          cooptraj::edge::add_run_options, kSubcommands);
  });
}
