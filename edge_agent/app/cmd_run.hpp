#pragma once
#include "subcommand.hpp"

namespace cooptraj::edge {
/// Adds -c/--config and -s/--set to `app` for the agent; the action runs it.
SubcommandAction add_run_options(CLI::App& app);
/// The `run` subcommand.
SubcommandAction add_run_command(CLI::App& parent);
}  // namespace cooptraj::edge
