#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {
/// `fusion_server map build -c AGENT.yaml [--set key=value ...] [--map-config FILE] [--map-set key=value ...]
///  --out MAPDIR`: a point-cloud map of one agent's recorded drive (paper section "HD map"), read through
/// the edge agent's own drivers and config; see the README's "fusion_server map build".
app::SubcommandAction add_map_build_command(CLI::App& map);
}  // namespace cooptraj::fusion
