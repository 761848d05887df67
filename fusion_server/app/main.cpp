// fusion_server: the fusion daemon and its offline tools, one program.
//   fusion_server [run] -c FILE [--set k=v]...   the daemon (DDS in, tables out)
//   fusion_server postprocess | postprocess-eval | eval | track-kitti | frenet ...   offline tools

#include <CLI/CLI.hpp>
#include <map>

#include "cmd_eval.hpp"
#include "cmd_frenet.hpp"
#include "cmd_postprocess.hpp"
#include "cmd_postprocess_eval.hpp"
#include "cmd_run.hpp"
#include "cmd_track_kitti.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/common/error.hpp"

namespace {

using cooptraj::fusion::SubcommandAction;
using cooptraj::fusion::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {
    cooptraj::fusion::add_run_command,
    cooptraj::fusion::add_postprocess_command,
    cooptraj::fusion::add_postprocess_eval_command,
    cooptraj::fusion::add_eval_command,
    cooptraj::fusion::add_track_kitti_command,
    cooptraj::fusion::add_frenet_command,
};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("fusion_server", [&] {
    CLI::App cli{"CoopTraj fusion server: agents over DDS in, map-frame trajectory tables out"};
    cli.require_subcommand(0, 1);
    // Without a subcommand, the top-level options run the daemon.
    const SubcommandAction run_default = cooptraj::fusion::add_run_options(cli);
    std::vector<std::pair<CLI::App*, SubcommandAction>> actions;
    for (const SubcommandFactory factory : kSubcommands) {
      const std::size_t before = cli.get_subcommands({}).size();
      SubcommandAction action = factory(cli);
      actions.emplace_back(cli.get_subcommands({}).at(before), std::move(action));
    }
    try {
      cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = cli.exit(e);
      return code == 0 ? 0 : cooptraj::exit_code::kConfigError;
    }
    for (auto& [sub, action] : actions) {
      if (sub->parsed()) return action();
    }
    return run_default();
  });
}
