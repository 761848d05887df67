#include "cooptraj/app/subcommands.hpp"

#include "cooptraj/common/error.hpp"

namespace cooptraj::app {

int run_subcommands(int argc, char** argv, const std::string& description, DefaultOptions default_options,
                    std::span<const SubcommandFactory> subcommands) {
  CLI::App cli{description};
  cli.require_subcommand(0, 1);
  const SubcommandAction run_default = default_options(cli);
  std::vector<std::pair<CLI::App*, SubcommandAction>> actions;
  for (const SubcommandFactory factory : subcommands) {
    const std::size_t before = cli.get_subcommands({}).size();
    SubcommandAction action = factory(cli);
    actions.emplace_back(cli.get_subcommands({}).at(before), std::move(action));
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : exit_code::kConfigError;
  }
  for (auto& [sub, action] : actions) {
    if (sub->parsed()) return action();
  }
  return run_default();
}

}  // namespace cooptraj::app
