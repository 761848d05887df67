#pragma once
/// @file subcommands.hpp
/// A CoopTraj program is one binary with subcommands: `run` (the default,
/// whose options also stand at the top level) and offline tools. Each
/// subcommand registers itself on the parent CLI: it adds its options and
/// returns the function to call when it was chosen.

#include <CLI/CLI.hpp>
#include <functional>
#include <span>
#include <string>

namespace cooptraj::app {

/// What main runs for a chosen subcommand; returns the exit code.
using SubcommandAction = std::function<int()>;

/// Adds a subcommand to `parent`; the returned action reads the parsed options.
using SubcommandFactory = SubcommandAction (*)(CLI::App& parent);

/// Adds the default command's options to `app` (the top level).
using DefaultOptions = SubcommandAction (*)(CLI::App& app);

/// Parses the command line and runs the chosen subcommand, or the default one
/// when none was named. A bad command line exits 2 (help exits 0). Call inside
/// run_main so errors are caught once.
int run_subcommands(int argc, char** argv, const std::string& description, DefaultOptions default_options,
                    std::span<const SubcommandFactory> subcommands);

}  // namespace cooptraj::app
