#include "cooptraj/app/subcommands.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <vector>

#include "cooptraj/common/error.hpp"

namespace cooptraj::app {

namespace {

/// This process's executable (Linux), or empty when /proc is not there.
std::string self_executable() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string{} : self.string();
}

/// Replaces this process with the program serving argv[1]; returns only by throwing.
[[noreturn]] void exec_handed_over(int argc, char** argv, std::string_view program) {
  const std::string path = handed_over_program(program, self_executable());
  std::vector<char*> args;
  std::string name(program);
  args.push_back(name.data());
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execvp(path.c_str(), args.data());
  throw Error("'" + std::string(argv[1]) + "' is served by " + std::string(program) + ", which could not be started (" +
              path + "): " + std::strerror(errno));
}

std::string handed_over_footer(std::span<const HandedOverCommand> handed_over) {
  std::map<std::string_view, std::string> by_program;
  for (const HandedOverCommand& c : handed_over) {
    std::string& names = by_program[c.program];
    names += (names.empty() ? "" : ", ") + std::string(c.name);
  }
  std::string footer;
  for (const auto& [program, names] : by_program) {
    footer += "Also (served by " + std::string(program) + "): " + names + "\n";
  }
  return footer;
}

}  // namespace

std::string handed_over_program(std::string_view program, const std::string& self) {
  if (!self.empty()) {
    const std::filesystem::path beside = std::filesystem::path(self).parent_path() / std::string(program);
    std::error_code ec;
    if (std::filesystem::is_regular_file(beside, ec)) return beside.string();
  }
  return std::string(program);
}

int run_subcommands(int argc, char** argv, const std::string& description, DefaultOptions default_options,
                    std::span<const SubcommandFactory> subcommands, std::span<const HandedOverCommand> handed_over) {
  if (argc > 1) {
    for (const HandedOverCommand& c : handed_over) {
      if (c.name == argv[1]) exec_handed_over(argc, argv, c.program);
    }
  }
  CLI::App cli{description};
  if (!handed_over.empty()) cli.footer(handed_over_footer(handed_over));
  cli.require_subcommand(default_options ? 0 : 1, 1);
  const SubcommandAction run_default = default_options ? default_options(cli) : SubcommandAction{};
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
