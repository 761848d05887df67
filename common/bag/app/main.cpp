// cooptraj-bag: DDS recording and replay in rosbag2-compatible sqlite3 bags.
//   cooptraj-bag record -o DIR [--topics T,...] [--vendor V] [--domain N] ...   record raw CDR samples
//   cooptraj-bag info BAG                                                       topics, counts, time range, rates
//   cooptraj-bag play BAG [--rate R | --fast] [--loop] [--topics ...] ...       replay on the recorded schedule

#include <iostream>

#include "bag_app.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"
#include "cooptraj/common/error.hpp"

namespace {

using cooptraj::app::SubcommandAction;
using cooptraj::app::SubcommandFactory;

/// There is no default command: without one, the user gets the usage.
SubcommandAction add_no_default(CLI::App& app) {
  app.require_subcommand(1, 1);
  return [] { return cooptraj::exit_code::kConfigError; };
}

SubcommandAction record(CLI::App& parent) { return cooptraj::bag_app::add_record_command(parent); }
SubcommandAction info(CLI::App& parent) { return cooptraj::bag_app::add_info_command(parent); }
SubcommandAction play(CLI::App& parent) { return cooptraj::bag_app::add_play_command(parent); }

constexpr SubcommandFactory kSubcommands[] = {record, info, play};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("cooptraj-bag", [&] {
    return cooptraj::app::run_subcommands(argc, argv,
                                          "CoopTraj bag tool: record, inspect and replay DDS samples (rosbag2 sqlite3)",
                                          add_no_default, kSubcommands);
  });
}
