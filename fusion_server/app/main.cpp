// fusion_server: subscribes to every agent on the DDS domain and writes the map-frame table.

#include <CLI/CLI.hpp>

#include "cooptraj/common/error.hpp"
#include "fusion_server_app.hpp"

int main(int argc, char** argv) {
  return cooptraj::app::run_main("fusion_server", [&] {
    CLI::App cli{"CoopTraj fusion server: agents over DDS in, map-frame tables out"};
    std::string config_path;
    std::vector<std::string> overrides;
    cli.add_option("-c,--config", config_path, "YAML configuration file")->required();
    cli.add_option("-s,--set", overrides, "override a config key, e.g. --set output.directory=out (repeatable)");
    try {
      cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = cli.exit(e);
      return code == 0 ? 0 : cooptraj::exit_code::kConfigError;
    }
    const auto config =
        cooptraj::config::load_file<cooptraj::fusion::FusionServerConfig>(config_path, {}, overrides);
    cooptraj::log::init(config.log);
    cooptraj::app::StopSignal::install();
    return cooptraj::fusion::run_fusion_server(config, std::filesystem::path(config_path).parent_path());
  });
}
