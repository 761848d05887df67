// cooptraj-bag info: topics, types, counts, duration, time range, per-topic rate.

#include <iostream>
#include <memory>

#include "bag_app.hpp"
#include "cooptraj/bag/storage.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::bag_app {

Action add_info_command(CLI::App& parent) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = parent.add_subcommand("info", "Print what a bag holds (trusting its databases)");
  cmd->add_option("bag", *path, "Bag directory or .db3 file")->required();
  return [path] {
    const bag::BagReader reader(*path);
    std::cout << bag::format_summary(reader.summary()) << std::flush;
    // Problems are printed in the report; a damaged bag still exits 0 when something was readable.
    return exit_code::kOk;
  };
}

}  // namespace cooptraj::bag_app
