// `fusion_server batch -c SERVER.yaml [--bag DIR]... [--agent AGENT.yaml]...`:
// the recorded drive processed offline, as fast as the CPU allows.
#include "cmd_batch.hpp"

#include "batch.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::fusion {

app::SubcommandAction add_batch_command(CLI::App& parent) {
  CLI::App* cmd = parent.add_subcommand(
      "batch", "process recorded drives offline (DDS recordings and/or agents' raw sensor recordings), no DDS");
  struct Options {
    std::string config_path;
    std::vector<std::string> overrides;
    std::vector<std::string> bags;
    std::vector<std::string> agents;
    std::vector<std::string> agent_overrides;
    std::size_t agent_threads = 0;
  };
  auto options = std::make_shared<Options>();
  cmd->add_option("-c,--config", options->config_path, "fusion server YAML configuration")->required();
  cmd->add_option("-s,--set", options->overrides, "override a server config key, e.g. --set output.directory=out");
  cmd->add_option("--bag", options->bags, "cooptraj-bag recording of the agents' DDS traffic (repeatable)");
  cmd->add_option("--agent", options->agents,
                  "edge agent configuration whose recorded sensors are detected here (repeatable)");
  cmd->add_option("--agent-set", options->agent_overrides,
                  "override a key of every agent config (source.data_dir=out/sim) or of one agent (cav1:lidar.path=x) (repeatable)");
  cmd->add_option("--agent-threads", options->agent_threads, "agents processed at once (0 = all)");
  return [options]() -> int {
    const auto config = config::load_file<FusionServerConfig>(options->config_path, {}, options->overrides);
    log::init(config.log);
    app::StopSignal::install();
    BatchInputs inputs;
    for (const auto& b : options->bags) inputs.dds_bags.emplace_back(b);
    for (const auto& a : options->agents) inputs.agent_configs.emplace_back(a);
    inputs.agent_overrides = options->agent_overrides;
    inputs.agent_threads = options->agent_threads;
    return run_batch(config, inputs);
  };
}

}  // namespace cooptraj::fusion
