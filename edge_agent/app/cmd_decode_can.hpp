#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::edge {
/// `edge_agent decode-can --input LOG --dbc FILE.dbc --out FILE.csv`: decodes a
/// candump -l log with a DBC into one CSV row per decoded signal and prints
/// what it read, decoded and rejected.
app::SubcommandAction add_decode_can_command(CLI::App& parent);
}  // namespace cooptraj::edge
