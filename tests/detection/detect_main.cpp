// Test harness: the `detect` subcommand in a program of its own, with the
// exit-code policy of cooptraj::app::run_main, so the CLI can be tested
// independently of the rest of edge_agent (same pattern as decode_gnss_main.cpp).
#include <CLI/CLI.hpp>
#include <iostream>

#include "cmd_detect.hpp"
#include "cooptraj/common/error.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"detect test harness"};
  cli.require_subcommand(1, 1);
  const auto action = cooptraj::edge::add_detect_command(cli);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? 0 : cooptraj::exit_code::kConfigError;
  }
  try {
    return action();
  } catch (const cooptraj::ConfigError& e) {
    std::cerr << "edge_agent: configuration error: " << e.what() << '\n';
    return cooptraj::exit_code::kConfigError;
  } catch (const std::exception& e) {
    std::cerr << "edge_agent: error: " << e.what() << '\n';
    return cooptraj::exit_code::kFailure;
  }
}
