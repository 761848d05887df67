#pragma once
/// @file subcommand.hpp
/// edge_agent is one program with subcommands: `run` (the default, publishes
/// over DDS) and offline tools (decode-lidar, decode-gnss, decode-can). Each
/// lives in app/cmd_<name>.cpp and registers itself on the parent CLI: it adds
/// its options and returns the function main calls when it was chosen.

#include <CLI/CLI.hpp>
#include <functional>

namespace cooptraj::edge {

/// What main runs for a chosen subcommand; returns the exit code.
using SubcommandAction = std::function<int()>;

/// Adds a subcommand to `parent`; the returned action reads the parsed options.
using SubcommandFactory = SubcommandAction (*)(CLI::App& parent);

}  // namespace cooptraj::edge
