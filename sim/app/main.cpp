// cooptraj-sim: simulates a scenario's agents and writes their sensor data and
// the ground truth.
//   cooptraj-sim --scenario default --duration 60 --seed 1 --out DIR [--live] [--set k=v]...

#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cooptraj/app/app.hpp"
#include "cooptraj/app/number_check.hpp"
#include "sim_runner.hpp"

namespace {

/// "default" or another bare name -> <scenario dir>/<name>.yaml; a path is kept.
std::filesystem::path resolve_scenario(const std::string& name) {
  const std::filesystem::path as_path(name);
  if (as_path.has_extension() || as_path.has_parent_path()) return as_path;
  const char* env = std::getenv("COOPTRAJ_SIM_SCENARIOS");
  const std::filesystem::path dir = env != nullptr ? std::filesystem::path(env) : std::filesystem::path(COOPTRAJ_SIM_SCENARIO_DIR);
  return dir / (name + ".yaml");
}

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("cooptraj-sim", [&] {
    CLI::App cli{"CoopTraj scenario simulator: two CAVs and a roadside unit in freeway traffic, as real sensor data "
                 "(VLP-32C pcap, INS / NovAtel / NMEA logs, candump) plus a Lanelet2 map and ground truth"};
    std::string scenario = "default";
    cooptraj::sim::SimOptions options;
    std::uint64_t seed = 0;
    cli.add_option("--scenario", scenario,
                   "scenario name (a file in deploy/sim/scenarios, e.g. default, urban) or a scenario YAML path")
        ->capture_default_str();
    cli.add_option("--duration", options.duration_s, "simulated seconds, at most a day (default: the scenario's)")
        ->check(cooptraj::app::finite_above(0.0, 86400.0));
    auto* seed_option = cli.add_option("--seed", seed, "random seed (default: the scenario's)")
                            ->check(cooptraj::app::integer_in(0, std::numeric_limits<long long>::max()));
    cli.add_option("--out", options.out_dir, "output folder (created)")->required();
    cli.add_option("--set", options.overrides, "override a scenario key, e.g. --set traffic.vehicles=40");
    cli.add_flag("--live", options.live,
                 "also stream LiDAR and GNSS over UDP at real time (the recordings are written as well)");
    cli.add_option("--live-host", options.live_host, "destination address of the live streams")->capture_default_str();
    cli.add_option("--live-delay", options.live_delay_s,
                   "--live: the drive starts this many seconds after launch (manifest and map are written at once; "
                   "at least 0.3)")
        ->capture_default_str()
        ->check(cooptraj::app::finite_number(0.0, 3600.0));
    cli.add_option("--threads", options.threads, "LiDAR simulation threads")
        ->capture_default_str()
        ->check(cooptraj::app::integer_in(1, 256));
    cli.add_flag("--quiet", options.quiet, "no progress lines");
    try {
      cli.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      const int code = cli.exit(e);
      return code == 0 ? 0 : 2;  // a bad command line: exit 2, as the other programs
    }
    if (seed_option->count() > 0) options.seed = seed;
    options.scenario = resolve_scenario(scenario);
    const cooptraj::sim::SimSummary s = cooptraj::sim::run_simulation(options);
    if (options.live) {
      fmt::print("streamed {:.1f} s at real time ({:.1f} s wall from launch), {} datagrams more than 5 ms late: ",
                 s.simulated_s, s.wall_s, s.late_live_packets);
    } else {
      fmt::print("simulated {:.1f} s in {:.1f} s wall ({:.1f}x real time): ", s.simulated_s, s.wall_s,
                 s.wall_s > 0 ? s.simulated_s / s.wall_s : 0.0);
    }
    fmt::print("{} LiDAR packets, {} truth rows, {} vehicles, {} GNSS samples, {} CAN frames -> {}\n", s.lidar_packets,
               s.truth_rows, s.vehicles_seen, s.ins_samples, s.can_frames, options.out_dir.string());
    return 0;
  });
}
