// edge_agent: publishes an agent's detections, ego state and status over DDS.

#include <CLI/CLI.hpp>

#include "cooptraj/common/error.hpp"
#include "edge_agent_app.hpp"

int main(int argc, char** argv) {
  return cooptraj::app::run_main("edge_agent", [&] {
    CLI::App cli{"CoopTraj edge agent: detections, ego state and status of one CAV or RSU over DDS"};
    std::string config_path;
    std::vector<std::string> overrides;
    cli.add_option("-c,--config", config_path, "YAML configuration file")->required();
    cli.add_option("-s,--set", overrides, "override a config key, e.g. --set dds.domain_id=7 (repeatable)");
    try {
      cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = cli.exit(e);
      return code == 0 ? 0 : cooptraj::exit_code::kConfigError;
    }
    const auto config = cooptraj::config::load_file<cooptraj::edge::EdgeAgentConfig>(config_path, {}, overrides);
    cooptraj::log::init(config.log);
    cooptraj::app::StopSignal::install();
    return cooptraj::edge::run_edge_agent(config, std::filesystem::path(config_path).parent_path());
  });
}
