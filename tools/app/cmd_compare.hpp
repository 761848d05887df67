#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// `fusion_server compare A.csv B.csv`: how far two output tables agree (metrics/table_compare.hpp).
app::SubcommandAction add_compare_command(CLI::App& parent);
}  // namespace cooptraj::fusion
