#pragma once
/// @file can_encoder.hpp
/// The simulator's vehicle CAN output: `VehicleSignals` (what the ECUs
/// measure) -> the frames of a vehicle's DBC -> `candump -l` lines, the exact
/// inverse of edge_agent's CAN path (cooptraj/can: dbc.hpp, decoder.hpp,
/// vehicle_state.hpp, candump.hpp).
///
/// Which DBC signal carries which quantity is the same `can::VehicleStateConfig`
/// edge_agent decodes with (the `vehicle_state:` section of
/// deploy/sim/can/<vehicle>.yaml), inverted: units come from the DBC signal
/// unit or the ref's `scale`, `invert` flips the sign, angular wheel speeds use
/// `wheel_radius_m`, gears go through `gear_values` and the signal's value
/// table. What VehicleState does not carry (accelerations, brake) is named in
/// the `sim_can:` section (`CanEncoderConfig`).
///
/// Quantisation follows each signal's DBC factor; values outside a signal's
/// range (or NaN) are clamped and counted (can/encoder.hpp), never thrown.
/// Pure: frames and text out, the caller writes files / buses.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cooptraj/can/dbc.hpp"
#include "cooptraj/can/encoder.hpp"
#include "cooptraj/can/frame.hpp"
#include "cooptraj/can/vehicle_state.hpp"
#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"
#include "cooptraj/config/config.hpp"

namespace cooptraj::sim {

/// What the vehicle's ECUs measure at one instant (SI units, vehicle body
/// frame x forward, y left, z up).
struct VehicleSignals {
  double speed_mps = 0.0;                            ///< vehicle reference speed [m/s]
  double wheel_speed_mps[4] = {0.0, 0.0, 0.0, 0.0};  ///< linear wheel speeds FL, FR, RL, RR [m/s]
  double yaw_rate_radps = 0.0;                       ///< counter-clockwise seen from above positive [rad/s]
  double steering_wheel_angle_rad = 0.0;             ///< steering wheel (not road wheel), left positive [rad]
  double longitudinal_accel_mps2 = 0.0;              ///< forward positive [m/s^2]
  double lateral_accel_mps2 = 0.0;                   ///< left positive [m/s^2]
  Gear gear = Gear::kDrive;
  double brake_pressure_bar = 0.0;                   ///< master-cylinder pressure [bar]
  bool brake_pressed = false;                        ///< brake pedal switch
};

/// Options of the CAN encoder.
struct CanEncoderConfig {
  /// Speed, wheel speeds (FL, FR, RL, RR order), yaw rate, steering wheel
  /// angle, gear: the mapping edge_agent decodes with. `steering_ratio` is
  /// not used (the signal is the steering-wheel angle).
  can::VehicleStateConfig mapping;
  can::SignalRef longitudinal_accel;  ///< optional, SI = physical * scale (0: unit must be m/s^2)
  can::SignalRef lateral_accel;       ///< optional, left positive after `invert`
  can::SignalRef brake_pressure;      ///< optional [bar] after scale (0: unit "bar")
  can::SignalRef brake_pressed;       ///< optional, 1 = pressed
  std::string interface = "can0";     ///< interface name in the frames / candump lines
  double default_period_ms = 20.0;    ///< transmit period of a message without an entry below [ms]
  std::map<std::string, double> period_ms;  ///< per DBC message name [ms]
  /// Receive stamps are rounded to this [ns] (candump records µs).
  DurationNs stamp_resolution_ns = 1000;
};

/// Binds `sim_can:` keys (longitudinal_accel, lateral_accel, brake_pressure,
/// brake_pressed, interface, default_period_ms, period_ms); the mapping comes
/// from the `vehicle_state:` section. Found by ADL.
void bind(config::Node& node, CanEncoderConfig& config);

/// Counters of an encoder.
struct CanEncoderStats {
  std::uint64_t frames = 0;
  std::uint64_t signals = 0;            ///< signal values written
  std::uint64_t clamped = 0;            ///< values clamped to the DBC / bit range (NaN included)
  std::uint64_t not_finite = 0;         ///< NaN / infinite inputs
  std::uint64_t gear_not_mapped = 0;    ///< a gear with no gear_values entry (raw 0 written)
  std::map<std::string, std::uint64_t> clamped_by_signal;  ///< "Message.Signal" -> count
};

/// Turns vehicle signals into DBC frames. Not thread-safe.
class CanEncoder {
 public:
  /// Resolves every mapped signal in `database` (which must outlive the
  /// encoder). Throws cooptraj::ConfigError naming the key for an unknown
  /// message / signal, a unit it cannot convert without `scale`, angular
  /// wheel speeds without wheel_radius_m, a period <= 0, or a gear label that
  /// is neither in the signal's value table nor a decimal raw value.
  CanEncoder(CanEncoderConfig config, const can::DbcDatabase& database);

  /// One frame of every message that carries a mapped signal, in DBC order,
  /// stamped `stamp_ns` (rounded to stamp_resolution_ns).
  [[nodiscard]] std::vector<can::CanFrame> encode_all(const VehicleSignals& signals, TimestampNs stamp_ns);
  /// The frames due at `now_ns` by each message's period (every message on
  /// the first call), stamped `now_ns`. Call at least as often as the
  /// shortest period; a late call sends each due message once.
  [[nodiscard]] std::vector<can::CanFrame> poll(const VehicleSignals& signals, TimestampNs now_ns);

  /// Names of the messages this encoder sends, in DBC order.
  [[nodiscard]] std::vector<std::string> message_names() const;
  [[nodiscard]] const CanEncoderStats& stats() const noexcept { return stats_; }

 private:
  enum class Quantity : std::uint8_t {
    kSpeed, kWheelFl, kWheelFr, kWheelRl, kWheelRr, kYawRate, kSteering, kLongAccel, kLatAccel, kBrakePressure,
    kBrakePressed, kGear
  };
  struct Binding {
    Quantity quantity = Quantity::kSpeed;
    const can::DbcSignal* signal = nullptr;
    double si_per_unit = 1.0;  ///< SI value = physical * si_per_unit (sign included)
  };
  struct Outgoing {
    const can::DbcMessage* message = nullptr;
    std::vector<Binding> bindings;
    DurationNs period_ns = 0;
    bool sent = false;
    TimestampNs next_due_ns = 0;
  };

  void bind_signal(const std::string& key, const can::SignalRef& ref, Quantity quantity, double si_per_unit_hint,
                   const char* kind);
  can::CanFrame encode_message(const Outgoing& out, const VehicleSignals& signals, TimestampNs stamp_ns);

  CanEncoderConfig config_;
  const can::DbcDatabase& database_;
  can::DbcEncoder encoder_;
  std::vector<Outgoing> outgoing_;
  std::map<Gear, double> gear_physical_;  ///< gear -> physical value of the gear signal
  CanEncoderStats stats_;
};

/// The `candump -l` line of a frame with its newline:
/// "(1700000000.123456) can0 123#DEADBEEF\n" (can::format_candump_line).
[[nodiscard]] std::string candump_line(const can::CanFrame& frame);

}  // namespace cooptraj::sim
