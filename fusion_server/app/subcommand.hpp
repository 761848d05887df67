#pragma once
/// @file subcommand.hpp
/// fusion_server is one program with subcommands (run, postprocess, eval,
/// track-kitti, frenet). Each lives in app/cmd_<name>.cpp and registers
/// itself on the parent CLI: it adds its options and returns the function
/// main calls when that subcommand was chosen.

#include <CLI/CLI.hpp>
#include <functional>

namespace cooptraj::fusion {

/// What main runs for a chosen subcommand; returns the exit code.
using SubcommandAction = std::function<int()>;

/// Adds a subcommand to `parent`; the returned action reads the parsed options.
using SubcommandFactory = SubcommandAction (*)(CLI::App& parent);

}  // namespace cooptraj::fusion
