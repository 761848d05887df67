#pragma once
#include "subcommand.hpp"

namespace cooptraj::edge {
/// The `decode-gnss` subcommand: NovAtel / NMEA logs and captures (raw file,
/// pcap / pcapng), INS CSV exports and ROS 1 NavSatFix bags to one CSV row
/// per solution.
SubcommandAction add_decode_gnss_command(CLI::App& parent);
}  // namespace cooptraj::edge
