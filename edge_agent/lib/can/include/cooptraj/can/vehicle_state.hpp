#pragma once
/// @file vehicle_state.hpp
/// Decoded CAN signals -> cooptraj::VehicleState (speed, yaw rate, steering
/// angle, gear and chosen raw signals), by a config that names DBC signals.
///
///     vehicle_state:
///       wheel_speeds:                      # mean of the wheels -> speed_mps
///         - {message: WheelSpeed_CG1, signal: WhlFl_W_Meas}
///         - {message: WheelSpeed_CG1, signal: WhlFr_W_Meas}
///       wheel_radius_m: 0.334              # rad/s wheel speeds need it
///       yaw_rate: {message: Yaw_Data, signal: VehYaw_W_Actl}
///       steering_angle: {message: Steering_Wheel_Data_CG1, signal: SteWhlRelInit_An_Sns}
///       steering_ratio: 14.8               # steering-wheel angle / road-wheel angle
///       extra_signals: [Cruise_Status.Set_Speed]
///
/// Units come from the DBC signal's unit ("km/h", "kph", "mph", "m/s",
/// "rad/s", "deg/s", "rad", "deg", ...) unless a `scale` is given.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/decoder.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::can {

/// One DBC signal feeding a vehicle-state field.
struct SignalRef {
  std::string message;  ///< DBC message name; empty = field not mapped
  std::string signal;   ///< DBC signal name
  /// SI value = physical value * scale; 0 = derive from the DBC unit.
  double scale = 0.0;
  bool invert = false;  ///< flip the sign (e.g. a clockwise-positive yaw rate)

  [[nodiscard]] bool mapped() const noexcept { return !message.empty() || !signal.empty(); }
};

/// Which signals make up the vehicle state.
struct VehicleStateConfig {
  SignalRef speed;                      ///< vehicle speed -> speed_mps; unmapped = mean of wheel_speeds
  std::vector<SignalRef> wheel_speeds;  ///< wheel speeds, linear (km/h, m/s) or angular (rad/s, rpm)
  double wheel_radius_m = 0.0;          ///< rolling radius for angular wheel speeds [m]; 0 = not given
  SignalRef yaw_rate;                   ///< -> yaw_rate [rad/s], positive counter-clockwise seen from above
  SignalRef steering_angle;             ///< -> steering_angle [rad] (divided by steering_ratio)
  double steering_ratio = 1.0;          ///< steering-wheel / road-wheel angle; 1 = the signal is the road-wheel angle
  SignalRef gear;                       ///< gear selector signal
  /// Gear by value-table label or decimal raw value, e.g. {"P": park, "4": drive}.
  std::map<std::string, Gear> gear_values;
  std::vector<std::string> extra_signals;  ///< "Message.Signal" copied into VehicleState::signals
  std::string frame_id = "base_link";      ///< header.frame_id of the state
};

/// YAML spellings of Gear: unknown, park, reverse, neutral, drive.
[[nodiscard]] const config::EnumNames<Gear>& gear_names();
/// Binds message, signal, scale, invert; found by ADL.
void bind(config::Node& node, SignalRef& ref);
/// Binds every VehicleStateConfig key; found by ADL.
void bind(config::Node& node, VehicleStateConfig& config);

/// Factor from a DBC unit to SI for a quantity kind, or nullopt for an unknown
/// unit. `kind` is "speed" (-> m/s), "angular_rate" (-> rad/s) or "angle" (-> rad).
[[nodiscard]] std::optional<double> unit_to_si(std::string_view unit, std::string_view kind) noexcept;

/// Keeps the latest value of every mapped signal and assembles VehicleState.
class VehicleStateMapper {
 public:
  /// Resolves every name against `database` (which must outlive the mapper).
  /// Throws cooptraj::ConfigError naming the key for an unknown message or
  /// signal, a mapped field without both message and signal, a unit it cannot convert without `scale`, angular wheel
  /// speeds without wheel_radius_m, or steering_ratio == 0.
  VehicleStateMapper(const VehicleStateConfig& config, const DbcDatabase& database);

  /// Takes the mapped signals of `message` (decoded with the same database),
  /// received with these stamps. Returns true when it changed the state.
  bool update(const DecodedMessage& message, std::optional<TimestampNs> sensor_stamp_ns, TimestampNs receive_stamp_ns);

  /// The state so far: the header carries the stamps of the latest frame that
  /// changed it (sensor stamp 0 when the device gave none), `agent_id` and
  /// `sequence_number` are for the publisher to fill.
  [[nodiscard]] const VehicleState& state() const noexcept { return state_; }
  /// Whether speed (from `speed` or every wheel) has been seen.
  [[nodiscard]] bool has_speed() const noexcept;

 private:
  enum class Field : std::uint8_t { kSpeed, kWheel, kYawRate, kSteering, kGear, kExtra };
  struct Target {
    Field field = Field::kExtra;
    std::size_t index = 0;  ///< wheel or extra index
    double factor = 1.0;
  };

  VehicleStateConfig config_;
  std::multimap<const DbcSignal*, Target> targets_;
  std::vector<std::optional<double>> wheel_mps_;
  bool speed_seen_ = false;
  VehicleState state_;
};

}  // namespace cooptraj::can
