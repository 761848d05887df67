#pragma once
#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::edge {
/// The `decode-gnss` subcommand: NovAtel / NMEA logs and captures (raw file,
/// pcap / pcapng), INS CSV exports and ROS 1 NavSatFix bags to one CSV row
/// per solution.
app::SubcommandAction add_decode_gnss_command(CLI::App& parent);
}  // namespace cooptraj::edge
