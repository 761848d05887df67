#pragma once
#include "subcommand.hpp"

namespace cooptraj::fusion {
/// `fusion_server batch`: offline processing of recorded drives (batch.hpp).
SubcommandAction add_batch_command(CLI::App& parent);
}  // namespace cooptraj::fusion
