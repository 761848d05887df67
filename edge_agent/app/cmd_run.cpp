// `edge_agent run -c FILE` (also plain `edge_agent -c FILE`): the agent.

#include "cmd_run.hpp"

#include "cooptraj/common/error.hpp"
#include "edge_agent_app.hpp"
#include "sensor_agent.hpp"

namespace cooptraj::edge {

app::SubcommandAction add_run_options(CLI::App& app) {
  struct Options {
    std::string config_path;
    std::vector<std::string> overrides;
  };
  auto options = std::make_shared<Options>();
  app.add_option("-c,--config", options->config_path, "YAML configuration file");
  app.add_option("-s,--set", options->overrides, "override a config key, e.g. --set dds.domain_id=7 (repeatable)");
  return [options]() -> int {
    if (options->config_path.empty()) throw ConfigError("--config is required");
    const auto config = config::load_file<EdgeAgentConfig>(options->config_path, {}, options->overrides);
    log::init(config.log);
    app::StopSignal::install();
    if (config.source.kind == SourceSection::Kind::kSensors) return run_sensor_agent(config);
    return run_edge_agent(config);
  };
}

app::SubcommandAction add_run_command(CLI::App& parent) {
  CLI::App* run = parent.add_subcommand("run", "run the agent: publish over DDS (the default without a subcommand)");
  return add_run_options(*run);
}

}  // namespace cooptraj::edge
