#pragma once
/// @file subcommands.hpp
/// A CoopTraj program is one binary with subcommands: `run` (the default,
/// whose options also stand at the top level) and offline tools. Each
/// subcommand registers itself on the parent CLI: it adds its options and
/// returns the function to call when it was chosen.
///
/// A subcommand may also be served by another program installed beside this
/// one, as `git` hands `git foo` to `git-foo`: `fusion_server batch ...` runs
/// `cooptraj-tools batch ...`, so the daemon links only what it runs.

#include <CLI/CLI.hpp>
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace cooptraj::app {

/// What main runs for a chosen subcommand; returns the exit code.
using SubcommandAction = std::function<int()>;

/// Adds a subcommand to `parent`; the returned action reads the parsed options.
using SubcommandFactory = SubcommandAction (*)(CLI::App& parent);

/// Adds the default command's options to `app` (the top level).
using DefaultOptions = SubcommandAction (*)(CLI::App& app);

/// A subcommand another program serves: `name` on this program's command line
/// runs `program name ARGS...` in its place.
struct HandedOverCommand {
  std::string_view name;     ///< e.g. "batch"
  std::string_view program;  ///< e.g. "cooptraj-tools": beside this program's executable, else on PATH
};

/// The program that serves a handed-over command: `program` in the directory of
/// `self` (this process's executable) when it exists there, else `program` itself
/// (looked up on PATH by the exec).
[[nodiscard]] std::string handed_over_program(std::string_view program, const std::string& self);

/// Parses the command line and runs the chosen subcommand, or the default one
/// when none was named (`default_options` null: a subcommand is required). A
/// first argument that names one of `handed_over` replaces this process with
/// the program that serves it (its arguments unchanged; a program that cannot
/// be started is one error that names it). A bad command line exits 2 (help
/// exits 0). Call inside run_main so errors are caught once.
int run_subcommands(int argc, char** argv, const std::string& description, DefaultOptions default_options,
                    std::span<const SubcommandFactory> subcommands,
                    std::span<const HandedOverCommand> handed_over = {});

}  // namespace cooptraj::app
