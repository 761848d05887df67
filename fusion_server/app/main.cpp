// fusion_server: the fusion daemon and its offline tools, one program.
//   fusion_server [run] -c FILE [--set k=v]...   the daemon (DDS in, tables out)
//   fusion_server postprocess | postprocess-eval | eval | track-kitti | frenet ...   offline tools

#include <map>

#include "cmd_batch.hpp"
#include "cmd_compare.hpp"
#include "cmd_eval.hpp"
#include "cmd_frenet.hpp"
#include "cmd_postprocess.hpp"
#include "cmd_postprocess_eval.hpp"
#include "cmd_run.hpp"
#include "cmd_track_kitti.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"

namespace {

using cooptraj::fusion::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {
    cooptraj::fusion::add_run_command,
    cooptraj::fusion::add_batch_command,
    cooptraj::fusion::add_compare_command,
    cooptraj::fusion::add_postprocess_command,
    cooptraj::fusion::add_postprocess_eval_command,
    cooptraj::fusion::add_eval_command,
    cooptraj::fusion::add_track_kitti_command,
    cooptraj::fusion::add_frenet_command,
};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("fusion_server", [&] {
    return cooptraj::app::run_subcommands(argc, argv,
                                          "CoopTraj fusion server: agents over DDS in, map-frame trajectory tables out",
                                          cooptraj::fusion::add_run_options, kSubcommands);
  });
}
