// Decoded signals -> VehicleState by config, and the config's errors.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "cooptraj/can/vehicle_state.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::can {
namespace {

constexpr const char* kDbc = R"(
BO_ 100 Speed: 8 X
 SG_ VehSpd : 0|16@1+ (0.01,0) [0|655.35] "km/h" X
 SG_ Yaw : 16|16@1- (0.01,0) [0|0] "deg/s" X
 SG_ Gear : 32|3@1+ (1,0) [0|0] "" X
 SG_ Other : 40|8@1+ (1,0) [0|0] "bar" X
BO_ 101 Wheels: 8 X
 SG_ Fl : 0|16@1+ (0.01,0) [0|0] "rad/s" X
 SG_ Fr : 16|16@1+ (0.01,0) [0|0] "rad/s" X
BO_ 102 Steer: 8 X
 SG_ Swa : 0|16@1- (0.1,0) [0|0] "deg" X
VAL_ 100 Gear 0 "P" 1 "R" 2 "N" 3 "D" ;
)";

DbcDatabase database() {
  std::istringstream in(kDbc);
  return parse_dbc(in, "vehicle.dbc");
}

CanFrame frame_of(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

TEST(VehicleStateMapper, MapsSpeedYawSteeringGearAndExtras) {
  const DbcDatabase db = database();
  const DbcDecoder decoder(db);
  VehicleStateConfig config;
  config.speed = {"Speed", "VehSpd"};
  config.yaw_rate = {"Speed", "Yaw"};
  config.steering_angle = {"Steer", "Swa"};
  config.steering_ratio = 15.0;
  config.gear = {"Speed", "Gear"};
  config.gear_values = {{"D", Gear::kDrive}, {"1", Gear::kReverse}};
  config.extra_signals = {"Speed.Other"};
  VehicleStateMapper mapper(config, db);
  EXPECT_FALSE(mapper.has_speed());
  // 3600 * 0.01 km/h = 36 km/h = 10 m/s; yaw -1000*0.01 = -10 deg/s; gear 3 = "D"; other 42.
  const auto m = decoder.decode(frame_of(100, {0x10, 0x0E, 0x18, 0xFC, 0x03, 42, 0, 0}));
  ASSERT_TRUE(m);
  EXPECT_TRUE(mapper.update(*m, std::nullopt, 1000));
  const auto s = decoder.decode(frame_of(102, {0xDC, 0x05}));  // 1500 * 0.1 = 150 deg at the wheel -> 10 deg
  ASSERT_TRUE(s);
  EXPECT_TRUE(mapper.update(*s, 1500, 2000));
  const VehicleState& v = mapper.state();
  EXPECT_TRUE(mapper.has_speed());
  EXPECT_NEAR(v.speed_mps, 10.0, 1e-9);
  EXPECT_NEAR(v.yaw_rate, -10.0 * std::numbers::pi / 180.0, 1e-9);
  EXPECT_NEAR(v.steering_angle, 10.0 * std::numbers::pi / 180.0, 1e-9);
  EXPECT_EQ(v.gear, Gear::kDrive);
  ASSERT_EQ(v.signals.size(), 1U);
  EXPECT_EQ(v.signals[0].name, "Speed.Other");
  EXPECT_DOUBLE_EQ(v.signals[0].value, 42.0);
  EXPECT_EQ(v.header.sensor_stamp_ns, 1500);
  EXPECT_EQ(v.header.receive_stamp_ns, 2000);
  EXPECT_EQ(v.header.frame_id, "base_link");
  // Gear by raw value when the label is not mapped.
  const auto r = decoder.decode(frame_of(100, {0, 0, 0, 0, 0x01, 0, 0, 0}));
  ASSERT_TRUE(r);
  mapper.update(*r, std::nullopt, 3000);
  EXPECT_EQ(mapper.state().gear, Gear::kReverse);
  const auto p = decoder.decode(frame_of(100, {0, 0, 0, 0, 0x00, 0, 0, 0}));
  mapper.update(*p, std::nullopt, 4000);
  EXPECT_EQ(mapper.state().gear, Gear::kUnknown);
}

TEST(VehicleStateMapper, AveragesAngularWheelSpeedsOnceAllWheelsSeen) {
  const DbcDatabase db = database();
  const DbcDecoder decoder(db);
  VehicleStateConfig config;
  config.wheel_speeds = {{"Wheels", "Fl"}, {"Wheels", "Fr"}};
  config.wheel_radius_m = 0.3;
  VehicleStateMapper mapper(config, db);
  // 40.00 and 42.00 rad/s -> mean 41 rad/s * 0.3 m = 12.3 m/s.
  const auto w = decoder.decode(frame_of(101, {0xA0, 0x0F, 0x68, 0x10}));
  ASSERT_TRUE(w);
  mapper.update(*w, std::nullopt, 1);
  EXPECT_TRUE(mapper.has_speed());
  EXPECT_NEAR(mapper.state().speed_mps, 12.3, 1e-9);
  // Unrelated messages change nothing.
  const auto other = decoder.decode(frame_of(102, {0, 0}));
  EXPECT_FALSE(mapper.update(*other, std::nullopt, 2));
}

TEST(VehicleStateMapper, ExplicitScaleAndInvertOverrideTheUnit) {
  const DbcDatabase db = database();
  VehicleStateConfig config;
  config.speed = {"Speed", "Other", 0.5, true};  // "bar" has no SI speed: a scale is required
  VehicleStateMapper mapper(config, db);
  const auto m = DbcDecoder(db).decode(frame_of(100, {0, 0, 0, 0, 0, 10, 0, 0}));
  mapper.update(*m, std::nullopt, 1);
  EXPECT_DOUBLE_EQ(mapper.state().speed_mps, -5.0);
}

void expect_config_error(const VehicleStateConfig& config, const std::string& fragment) {
  const DbcDatabase db = database();
  try {
    VehicleStateMapper mapper(config, db);
    FAIL() << "no error, expected: " << fragment;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(VehicleStateMapper, RejectsBadConfigNamingTheKey) {
  VehicleStateConfig unknown_message;
  unknown_message.speed = {"Nope", "VehSpd"};
  expect_config_error(unknown_message, "vehicle_state.speed: no message 'Nope'");
  VehicleStateConfig unknown_signal;
  unknown_signal.yaw_rate = {"Speed", "Nope"};
  expect_config_error(unknown_signal, "vehicle_state.yaw_rate: message Speed has no signal 'Nope'");
  VehicleStateConfig no_radius;
  no_radius.wheel_speeds = {{"Wheels", "Fl"}};
  expect_config_error(no_radius, "wheel_radius_m");
  VehicleStateConfig bad_unit;
  bad_unit.speed = {"Speed", "Other"};
  expect_config_error(bad_unit, "cannot convert unit 'bar'");
  VehicleStateConfig half;
  half.speed.message = "Speed";
  expect_config_error(half, "vehicle_state.speed: needs both message and signal");
  VehicleStateConfig bad_extra;
  bad_extra.extra_signals = {"NoDot"};
  expect_config_error(bad_extra, "vehicle_state.extra_signals[0]");
}

TEST(VehicleStateConfig, BindsFromYaml) {
  const auto config = config::load_string<VehicleStateConfig>(R"(
vehicle_state:
  wheel_speeds:
    - {message: Wheels, signal: Fl}
    - {message: Wheels, signal: Fr}
  wheel_radius_m: 0.334
  yaw_rate: {message: Speed, signal: Yaw, invert: true}
  gear: {message: Speed, signal: Gear}
  gear_values: {P: park, D: drive}
  extra_signals: [Speed.Other]
)",
                                                              "edge.yaml", "vehicle_state");
  ASSERT_EQ(config.wheel_speeds.size(), 2U);
  EXPECT_EQ(config.wheel_speeds[1].signal, "Fr");
  EXPECT_DOUBLE_EQ(config.wheel_radius_m, 0.334);
  EXPECT_TRUE(config.yaw_rate.invert);
  EXPECT_EQ(config.gear_values.at("D"), Gear::kDrive);
  EXPECT_THROW((void)config::load_string<VehicleStateConfig>("vehicle_state: {gear_values: {P: parked}}\n", "e.yaml",
                                                             "vehicle_state"),
               ConfigError);
  EXPECT_THROW(
      (void)config::load_string<VehicleStateConfig>("vehicle_state: {speed: {mesage: A}}\n", "e.yaml", "vehicle_state"),
      ConfigError);
}

TEST(UnitToSi, ConvertsCommonCanUnits) {
  EXPECT_DOUBLE_EQ(*unit_to_si("km/h", "speed"), 1.0 / 3.6);
  EXPECT_DOUBLE_EQ(*unit_to_si("KPH", "speed"), 1.0 / 3.6);
  EXPECT_DOUBLE_EQ(*unit_to_si("mph", "speed"), 0.44704);
  EXPECT_DOUBLE_EQ(*unit_to_si("deg/s", "angular_rate"), std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(*unit_to_si("rad/s", "angular_rate"), 1.0);
  EXPECT_DOUBLE_EQ(*unit_to_si("deg", "angle"), std::numbers::pi / 180.0);
  EXPECT_FALSE(unit_to_si("km/h", "angle"));
  EXPECT_FALSE(unit_to_si("", "speed"));
}

}  // namespace
}  // namespace cooptraj::can
