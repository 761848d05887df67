// Test harness: the `detect` subcommand in a program of its own, run as edge_agent
// runs it (run_subcommands inside run_main: the same exit codes and error lines),
// so the CLI is tested independently of the rest of edge_agent.
#include "cmd_detect.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"

int main(int argc, char** argv) {
  constexpr cooptraj::app::SubcommandFactory kCommands[] = {cooptraj::edge::add_detect_command};
  return cooptraj::app::run_main("edge_agent", [&] {
    return cooptraj::app::run_subcommands(argc, argv, "detect test harness", nullptr, kCommands);
  });
}
