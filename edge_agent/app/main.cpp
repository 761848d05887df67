// edge_agent: an agent's detections, ego state and status over DDS, and its offline tools.
//   edge_agent [run] -c FILE [--set k=v]...   the agent
//   edge_agent decode-lidar | decode-gnss | decode-can ...   offline decoding tools

#include <CLI/CLI.hpp>

#include "cmd_decode_can.hpp"
#include "cmd_decode_gnss.hpp"
#include "cmd_decode_lidar.hpp"
#include "cmd_run.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/common/error.hpp"

namespace {

using cooptraj::edge::SubcommandAction;
using cooptraj::edge::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {
    cooptraj::edge::add_run_command,
    cooptraj::edge::add_decode_lidar_command,
    cooptraj::edge::add_decode_gnss_command,
    cooptraj::edge::add_decode_can_command,
};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("edge_agent", [&] {
    CLI::App cli{"CoopTraj edge agent: detections, ego state and status of one CAV or RSU over DDS"};
    cli.require_subcommand(0, 1);
    const SubcommandAction run_default = cooptraj::edge::add_run_options(cli);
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
