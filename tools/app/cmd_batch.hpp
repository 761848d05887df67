#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// `fusion_server batch`: offline processing of recorded drives (batch.hpp).
app::SubcommandAction add_batch_command(CLI::App& parent);
}  // namespace cooptraj::fusion
