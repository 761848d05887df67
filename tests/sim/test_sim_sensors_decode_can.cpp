// `edge_agent decode-can` reads a simulated drive with the shipped DBC: the
// command the brief documents works on the simulator's candump output.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "cmd_decode_can.hpp"
#include "cooptraj/can/dbc.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/sim/can_encoder.hpp"

namespace cooptraj::sim {
namespace {

namespace fs = std::filesystem;

TEST(SimDecodeCan, EdgeAgentDecodesASimulatedFordDriveWithTheShippedDbc) {
  const std::string deploy = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/sim/";
  const std::string dbc_path = deploy + "dbc/cooptraj_sim_ford.dbc";
  const std::string yaml_path = deploy + "can/cav2_ford.yaml";
  std::ifstream dbc_in(dbc_path);
  ASSERT_TRUE(dbc_in) << dbc_path;
  const can::DbcDatabase db = can::parse_dbc(dbc_in, dbc_path);
  CanEncoderConfig config = config::load_file<CanEncoderConfig>(yaml_path, "sim_can");
  config.mapping = config::load_file<can::VehicleStateConfig>(yaml_path, "vehicle_state");
  CanEncoder encoder(config, db);

  const fs::path dir = fs::temp_directory_path() / ("cooptraj_sim_decode_can_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::size_t frames = 0;
  {
    std::ofstream log(dir / "cav2.candump");
    VehicleSignals v;
    v.speed_mps = 25.0;
    for (double& w : v.wheel_speed_mps) w = 25.0;
    v.yaw_rate_radps = 0.1;
    for (int ms = 0; ms < 1000; ++ms) {
      for (const can::CanFrame& f : encoder.poll(v, 1'700'000'000'000'000'000 + ms * kNsPerMs)) {
        log << candump_line(f);
        ++frames;
      }
    }
  }
  CLI::App app{"test"};
  app::SubcommandAction action = edge::add_decode_can_command(app);
  std::vector<std::string> args = {"edge_agent", "decode-can", "--input", (dir / "cav2.candump").string(), "--dbc",
                                   dbc_path, "--out", (dir / "cav2.csv").string()};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  app.parse(static_cast<int>(argv.size()), argv.data());
  testing::internal::CaptureStdout();
  const int rc = action();
  const std::string printed = testing::internal::GetCapturedStdout();
  EXPECT_EQ(rc, 0);
  EXPECT_NE(printed.find("decoded " + std::to_string(frames) + " frames"), std::string::npos) << printed;
  EXPECT_NE(printed.find("not decoded: 0 frames"), std::string::npos) << printed;
  EXPECT_NE(printed.find("values outside the DBC range: 0"), std::string::npos) << printed;

  // Veh_V_ActlEng rows carry 90 kph; VehYaw_W_Actl -0.1 rad/s (the DBC's clockwise sign).
  std::ifstream csv(dir / "cav2.csv");
  std::string line;
  std::map<std::string, std::string> last;
  while (std::getline(csv, line)) {
    const auto c4 = line.find(',', line.find(',', line.find(',', line.find(',') + 1) + 1) + 1);
    const auto c5 = line.find(',', c4 + 1);
    if (c4 == std::string::npos || c5 == std::string::npos) continue;
    last[line.substr(c4 + 1, c5 - c4 - 1)] = line.substr(c5 + 1, line.find(',', c5 + 1) - c5 - 1);
  }
  EXPECT_NEAR(std::stod(last.at("Veh_V_ActlEng")), 90.0, 0.005);
  EXPECT_NEAR(std::stod(last.at("VehYaw_W_Actl")), -0.1, 0.0001);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cooptraj::sim
