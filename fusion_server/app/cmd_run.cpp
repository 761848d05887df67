// `fusion_server run -c FILE` (also plain `fusion_server -c FILE`): the daemon.

#include "cmd_run.hpp"

#include "cooptraj/common/error.hpp"
#include "fusion_server_app.hpp"

namespace cooptraj::fusion {

app::SubcommandAction add_run_options(CLI::App& app) {
  struct Options {
    std::string config_path;
    std::vector<std::string> overrides;
  };
  auto options = std::make_shared<Options>();
  app.add_option("-c,--config", options->config_path, "YAML configuration file");
  app.add_option("-s,--set", options->overrides,
                 "override a config key, e.g. --set output.directory=out (repeatable)");
  return [options]() -> int {
    if (options->config_path.empty()) throw ConfigError("--config is required");
    const auto config = config::load_file<FusionServerConfig>(options->config_path, {}, options->overrides);
    log::init(config.log);
    app::StopSignal::install();
    return run_fusion_server(config);
  };
}

app::SubcommandAction add_run_command(CLI::App& parent) {
  CLI::App* run = parent.add_subcommand("run", "run the fusion daemon (the default without a subcommand)");
  return add_run_options(*run);
}

}  // namespace cooptraj::fusion
