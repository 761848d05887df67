#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// Adds -c/--config and -s/--set to `app` for the daemon; the action runs it.
app::SubcommandAction add_run_options(CLI::App& app);
/// The `run` subcommand.
app::SubcommandAction add_run_command(CLI::App& parent);
}  // namespace cooptraj::fusion
