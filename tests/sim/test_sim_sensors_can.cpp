// The simulator's CAN encoder with the shipped vehicle files
// (deploy/sim/dbc/*.dbc, deploy/sim/can/*.yaml), round-tripped through
// edge_agent's CAN path: candump line -> parse_candump_line -> DbcDecoder ->
// VehicleStateMapper, with the same mapping file both ways.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <ostream>
#include <random>
#include <sstream>
#include <string>

#include "cooptraj/can/candump.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/can/vehicle_state.hpp"
#include "cooptraj/common/error.hpp"
#include "cooptraj/config/config.hpp"
#include "cooptraj/sim/can_encoder.hpp"

namespace cooptraj::sim {
namespace {

const std::string kDeploy = std::string(COOPTRAJ_SOURCE_DIR) + "/deploy/sim/";
constexpr TimestampNs kT0 = 1'700'000'000'000'000'000;
constexpr double kPi = 3.14159265358979323846;

struct Vehicle {
  const char* name;
  const char* dbc;
  const char* yaml;
};
constexpr Vehicle kVehicles[] = {{"cav1_tesla", "dbc/cooptraj_sim_tesla.dbc", "can/cav1_tesla.yaml"},
                                 {"cav2_ford", "dbc/cooptraj_sim_ford.dbc", "can/cav2_ford.yaml"}};
/// gtest prints the vehicle by name.
void PrintTo(const Vehicle& v, std::ostream* os) { *os << v.name; }

can::DbcDatabase load_dbc(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open");
  return can::parse_dbc(in, path);
}

CanEncoderConfig load_config(const std::string& path) {
  CanEncoderConfig c = config::load_file<CanEncoderConfig>(path, "sim_can");
  c.mapping = config::load_file<can::VehicleStateConfig>(path, "vehicle_state");
  return c;
}

VehicleSignals random_signals(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VehicleSignals v;
  v.speed_mps = 20.0 + 15.0 * u(rng);
  for (double& w : v.wheel_speed_mps) w = v.speed_mps + 0.3 * u(rng);
  v.yaw_rate_radps = 0.5 * u(rng);
  v.steering_wheel_angle_rad = 6.0 * u(rng);
  v.longitudinal_accel_mps2 = 3.0 * u(rng);
  v.lateral_accel_mps2 = 4.0 * u(rng);
  v.brake_pressure_bar = 40.0 + 40.0 * u(rng);
  v.brake_pressed = u(rng) > 0;
  static constexpr Gear kGears[] = {Gear::kPark, Gear::kReverse, Gear::kNeutral, Gear::kDrive};
  v.gear = kGears[rng() % 4];
  return v;
}

/// The value of "Message.Signal" in a VehicleState's extra signals.
double extra(const VehicleState& s, const std::string& name) {
  for (const CanSignal& c : s.signals) {
    if (c.name == name) return c.value;
  }
  ADD_FAILURE() << "no extra signal " << name;
  return std::numeric_limits<double>::quiet_NaN();
}

TEST(SimCanFiles, ShippedDbcsParseAndDifferLikeRealVehicles) {
  const can::DbcDatabase tesla = load_dbc(kDeploy + kVehicles[0].dbc);
  const can::DbcDatabase ford = load_dbc(kDeploy + kVehicles[1].dbc);
  for (const can::DbcDatabase* db : {&tesla, &ford}) {
    EXPECT_GE(db->messages.size(), 6U) << db->source;
    EXPECT_EQ(db->dangling_references, 0U) << db->source;
    EXPECT_FALSE(db->comment.empty());
    for (const can::DbcMessage& m : db->messages) {
      EXPECT_FALSE(m.comment.empty()) << m.name;
      for (const can::DbcSignal& s : m.signals) {
        EXPECT_TRUE(can::signal_fits(s, m.dlc)) << m.name << "." << s.name;
        EXPECT_TRUE(s.has_range()) << m.name << "." << s.name;
      }
    }
  }
  for (const can::DbcMessage& m : tesla.messages) {
    for (const can::DbcSignal& s : m.signals) EXPECT_EQ(s.byte_order, can::ByteOrder::kIntel) << s.name;
    EXPECT_EQ(ford.find_message(m.id, false), nullptr) << "ids overlap: " << m.id;
  }
  for (const can::DbcMessage& m : ford.messages) {
    for (const can::DbcSignal& s : m.signals) EXPECT_EQ(s.byte_order, can::ByteOrder::kMotorola) << s.name;
  }
  EXPECT_EQ(tesla.find_message("DI_speed")->find_signal("DI_vehicleSpeed")->unit, "kph");
  EXPECT_EQ(ford.find_message("WheelSpeed_CG1")->find_signal("WhlFl_W_Meas")->unit, "rad/s");
  EXPECT_TRUE(ford.find_message("Yaw_Data")->find_signal("VehYaw_W_Actl")->is_signed);
}

class SimCanRoundTrip : public ::testing::TestWithParam<Vehicle> {};

TEST_P(SimCanRoundTrip, EveryMappedSignalSurvivesCandumpAndTheDecoder) {
  const Vehicle& vehicle = GetParam();
  const can::DbcDatabase db = load_dbc(kDeploy + vehicle.dbc);
  const CanEncoderConfig config = load_config(kDeploy + vehicle.yaml);
  CanEncoder encoder(config, db);
  const can::DbcDecoder decoder(db);
  can::VehicleStateMapper mapper(config.mapping, db);
  EXPECT_EQ(encoder.message_names().size(), db.messages.size());

  // Quantisation per DBC factor, in SI.
  auto step = [&](const can::SignalRef& ref, double si_per_unit) {
    return std::abs(db.find_message(ref.message)->find_signal(ref.signal)->scale * si_per_unit);
  };
  const double speed_tol = 0.5 * step(config.mapping.speed, 1 / 3.6) + 1e-9;
  const double wheel_radius = config.mapping.wheel_radius_m;
  const double wheel_tol =
      0.5 * step(config.mapping.wheel_speeds[0], wheel_radius > 0 ? wheel_radius : 1 / 3.6) + 1e-9;
  const double yaw_tol = 0.5 * step(config.mapping.yaw_rate, 1.0) + 1e-9;
  const double steer_tol = 0.5 * step(config.mapping.steering_angle, kPi / 180) / config.mapping.steering_ratio + 1e-9;

  std::mt19937_64 rng(2024);
  for (int i = 0; i < 300; ++i) {
    const VehicleSignals v = random_signals(rng);
    const TimestampNs t = kT0 + TimestampNs{i} * 20'000'000 + 417;
    std::string log;
    for (const can::CanFrame& f : encoder.encode_all(v, t)) log += candump_line(f);
    std::istringstream in(log);
    can::CandumpReader reader(in);
    std::map<std::string, double> wheel;  // signal -> m/s
    for (auto item = reader.next(); item.kind != can::CandumpReader::Item::Kind::kEnd; item = reader.next()) {
      ASSERT_EQ(item.kind, can::CandumpReader::Item::Kind::kFrame) << item.rejection.status.to_string();
      EXPECT_EQ(item.frame.receive_stamp_ns, kT0 + TimestampNs{i} * 20'000'000);  // rounded to µs
      EXPECT_EQ(item.frame.interface, "can0");
      const auto decoded = decoder.decode(item.frame);
      ASSERT_TRUE(decoded) << decoded.status().to_string();
      for (const can::DecodedSignal& s : decoded->signals) EXPECT_FALSE(s.out_of_range) << s.signal->name;
      mapper.update(*decoded, item.frame.sensor_stamp_ns, item.frame.receive_stamp_ns);
      for (const can::DecodedSignal& s : decoded->signals) {
        wheel[s.signal->name] = s.value * (wheel_radius > 0 ? wheel_radius : 1 / 3.6);
      }
    }
    EXPECT_EQ(reader.counters().frames, db.messages.size());
    const VehicleState& s = mapper.state();
    ASSERT_TRUE(mapper.has_speed());
    EXPECT_NEAR(s.speed_mps, v.speed_mps, speed_tol);
    EXPECT_NEAR(s.yaw_rate, v.yaw_rate_radps, yaw_tol);
    EXPECT_NEAR(s.steering_angle, v.steering_wheel_angle_rad / config.mapping.steering_ratio, steer_tol);
    EXPECT_EQ(s.gear, v.gear);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_NEAR(wheel.at(config.mapping.wheel_speeds[k].signal), v.wheel_speed_mps[k], wheel_tol) << k;
    }
    // Extras are raw physical values: the lateral sign follows each DBC.
    const double lat_sign = config.lateral_accel.invert ? -1.0 : 1.0;
    const std::string lon_name = config.longitudinal_accel.message + "." + config.longitudinal_accel.signal;
    const std::string lat_name = config.lateral_accel.message + "." + config.lateral_accel.signal;
    const std::string brake_name = config.brake_pressure.message + "." + config.brake_pressure.signal;
    const std::string pedal_name = config.brake_pressed.message + "." + config.brake_pressed.signal;
    EXPECT_NEAR(extra(s, lon_name), v.longitudinal_accel_mps2, 0.00126);
    EXPECT_NEAR(lat_sign * extra(s, lat_name), v.lateral_accel_mps2, 0.00126);
    EXPECT_NEAR(extra(s, brake_name), v.brake_pressure_bar, 0.126);
    EXPECT_EQ(extra(s, pedal_name), v.brake_pressed ? 1.0 : 0.0);
  }
  EXPECT_EQ(encoder.stats().clamped, 0U);
  EXPECT_EQ(encoder.stats().gear_not_mapped, 0U);
}

INSTANTIATE_TEST_SUITE_P(ShippedVehicles, SimCanRoundTrip, ::testing::ValuesIn(kVehicles),
                         [](const ::testing::TestParamInfo<Vehicle>& p) { return std::string(p.param.name); });

TEST(SimCanEncoder, ClampsAndCountsOutOfRangeAndNanInputs) {
  const can::DbcDatabase db = load_dbc(kDeploy + kVehicles[1].dbc);
  const CanEncoderConfig config = load_config(kDeploy + kVehicles[1].yaml);
  CanEncoder encoder(config, db);
  const can::DbcDecoder decoder(db);
  can::VehicleStateMapper mapper(config.mapping, db);
  VehicleSignals v;
  v.speed_mps = 500.0;                                             // > 655.35 kph
  v.yaw_rate_radps = std::numeric_limits<double>::quiet_NaN();     // sensor dropout
  v.steering_wheel_angle_rad = -1e6;                               // < -1600 deg
  for (double& w : v.wheel_speed_mps) w = -3.0;                    // below 0 rad/s
  for (const can::CanFrame& f : encoder.encode_all(v, kT0)) {
    const auto d = decoder.decode(*can::parse_candump_line(candump_line(f)));
    ASSERT_TRUE(d);
    for (const can::DecodedSignal& s : d->signals) EXPECT_FALSE(s.out_of_range) << s.signal->name;
    mapper.update(*d, std::nullopt, f.receive_stamp_ns);
  }
  EXPECT_NEAR(mapper.state().speed_mps, 655.35 / 3.6, 1e-9);
  EXPECT_EQ(mapper.state().yaw_rate, 0.0);
  EXPECT_NEAR(mapper.state().steering_angle, -1600.0 * kPi / 180.0 / 14.8, 1e-9);
  const CanEncoderStats& st = encoder.stats();
  EXPECT_EQ(st.not_finite, 1U);
  EXPECT_EQ(st.clamped, 7U);  // speed, yaw (NaN), steering, four wheels
  EXPECT_EQ(st.clamped_by_signal.at("Yaw_Data.VehYaw_W_Actl"), 1U);
  EXPECT_EQ(st.clamped_by_signal.at("EngVehicleSpThrottle2.Veh_V_ActlEng"), 1U);
}

TEST(SimCanEncoder, PollSendsEachMessageAtItsPeriod) {
  const can::DbcDatabase db = load_dbc(kDeploy + kVehicles[0].dbc);
  const CanEncoderConfig config = load_config(kDeploy + kVehicles[0].yaml);
  CanEncoder encoder(config, db);
  std::map<std::string, int> count;
  const VehicleSignals v;
  for (int ms = 0; ms < 1000; ++ms) {
    for (const can::CanFrame& f : encoder.poll(v, kT0 + ms * kNsPerMs)) {
      ++count[db.find_message(f.id, f.extended)->name];
      EXPECT_EQ(f.receive_stamp_ns, kT0 + ms * kNsPerMs);
    }
  }
  EXPECT_EQ(count.at("RCM_inertial1"), 100);
  EXPECT_EQ(count.at("SCCM_steeringAngleSensor"), 100);
  EXPECT_EQ(count.at("DI_speed"), 50);
  EXPECT_EQ(count.at("ESP_wheelSpeeds"), 50);
  EXPECT_EQ(count.at("DI_systemStatus"), 10);
}

TEST(SimCanEncoder, WritesCandumpLogLines) {
  const can::DbcDatabase db = load_dbc(kDeploy + kVehicles[0].dbc);
  CanEncoder encoder(load_config(kDeploy + kVehicles[0].yaml), db);
  VehicleSignals v;
  v.speed_mps = 10.0;  // 36 kph -> raw (36 + 40) / 0.08 = 950 = 0x3B6
  const auto frames = encoder.encode_all(v, kT0 + 123'456'400);
  std::string speed_line;
  for (const can::CanFrame& f : frames) {
    if (f.id == 599) speed_line = candump_line(f);
  }
  // DI_vehicleSpeed is bits 12..23 (Intel): byte 1 = 0x60, byte 2 = 0x3B.
  EXPECT_EQ(speed_line, "(1700000000.123456) can0 257#00603B0000000000\n");
}

TEST(SimCanEncoder, RejectsAMappingTheDbcCannotCarry) {
  const can::DbcDatabase db = load_dbc(kDeploy + kVehicles[1].dbc);
  CanEncoderConfig config = load_config(kDeploy + kVehicles[1].yaml);
  CanEncoderConfig no_radius = config;
  no_radius.mapping.wheel_radius_m = 0.0;
  EXPECT_THROW(CanEncoder(no_radius, db), ConfigError);
  CanEncoderConfig bad_signal = config;
  bad_signal.mapping.yaw_rate.signal = "Nope";
  EXPECT_THROW(CanEncoder(bad_signal, db), ConfigError);
  CanEncoderConfig bad_gear = config;
  bad_gear.mapping.gear_values["Ludicrous"] = Gear::kDrive;
  EXPECT_THROW(CanEncoder(bad_gear, db), ConfigError);
  CanEncoderConfig bad_period = config;
  bad_period.period_ms["NoSuchMessage"] = 10.0;
  EXPECT_THROW(CanEncoder(bad_period, db), ConfigError);
}

TEST(SimCanEncoder, OutputIsDeterministic) {
  const can::DbcDatabase db = load_dbc(kDeploy + kVehicles[1].dbc);
  const CanEncoderConfig config = load_config(kDeploy + kVehicles[1].yaml);
  CanEncoder a(config, db), b(config, db);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 50; ++i) {
    const VehicleSignals v = random_signals(rng);
    EXPECT_EQ(a.encode_all(v, kT0 + i), b.encode_all(v, kT0 + i));
  }
}

}  // namespace
}  // namespace cooptraj::sim
