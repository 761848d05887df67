#include "cooptraj/sim/can_encoder.hpp"

#include <algorithm>
#include <charconv>
#include <iterator>
#include <cmath>
#include <optional>

#include "cooptraj/can/candump.hpp"
#include "cooptraj/common/error.hpp"

namespace cooptraj::sim {
namespace {

const can::DbcSignal& resolve(const can::DbcDatabase& db, const std::string& key, const can::SignalRef& ref,
                              const can::DbcMessage*& message) {
  if (ref.message.empty() || ref.signal.empty()) throw ConfigError(key + ": needs both message and signal");
  message = db.find_message(ref.message);
  if (message == nullptr) throw ConfigError(key + ": no message '" + ref.message + "' in " + db.source);
  const can::DbcSignal* s = message->find_signal(ref.signal);
  if (s == nullptr) throw ConfigError(key + ": message " + ref.message + " has no signal '" + ref.signal + "'");
  return *s;
}

/// SI per physical unit for a DBC unit outside VehicleState's kinds.
std::optional<double> extra_unit_to_si(const std::string& unit, std::string_view kind) {
  if (kind == "acceleration" && (unit == "m/s^2" || unit == "m/s2" || unit == "m/s/s")) return 1.0;
  if (kind == "acceleration" && unit == "g") return 9.80665;
  if (kind == "pressure" && unit == "bar") return 1.0;
  if (kind == "pressure" && unit == "kPa") return 0.01;
  if (kind == "pressure" && unit == "MPa") return 10.0;
  if (kind == "switch") return 1.0;
  return can::unit_to_si(unit, kind);
}

}  // namespace

void bind(config::Node& node, CanEncoderConfig& config) {
  node.optional("longitudinal_accel", config.longitudinal_accel);
  node.optional("lateral_accel", config.lateral_accel);
  node.optional("brake_pressure", config.brake_pressure);
  node.optional("brake_pressed", config.brake_pressed);
  node.optional("interface", config.interface);
  node.optional("default_period_ms", config.default_period_ms, config::greater_than(0.0));
  node.optional("period_ms", config.period_ms);
}

CanEncoder::CanEncoder(CanEncoderConfig config, const can::DbcDatabase& database)
    : config_(std::move(config)), database_(database), encoder_(database) {
  if (!(config_.default_period_ms > 0.0)) throw ConfigError("sim_can.default_period_ms: must be > 0");
  if (config_.stamp_resolution_ns <= 0) throw ConfigError("sim_can.stamp_resolution_ns: must be > 0");
  const can::VehicleStateConfig& m = config_.mapping;
  if (m.speed.mapped()) bind_signal("vehicle_state.speed", m.speed, Quantity::kSpeed, 0.0, "speed");
  if (m.wheel_speeds.size() > 4) throw ConfigError("vehicle_state.wheel_speeds: at most 4 wheels (FL, FR, RL, RR)");
  static constexpr Quantity kWheels[] = {Quantity::kWheelFl, Quantity::kWheelFr, Quantity::kWheelRl,
                                         Quantity::kWheelRr};
  for (std::size_t i = 0; i < m.wheel_speeds.size(); ++i) {
    const std::string key = "vehicle_state.wheel_speeds[" + std::to_string(i) + "]";
    const can::SignalRef& ref = m.wheel_speeds[i];
    const can::DbcMessage* msg = nullptr;
    const can::DbcSignal& s = resolve(database_, key, ref, msg);
    // Same rules as VehicleStateMapper: a linear unit (or scale), else angular x radius.
    double factor = 0.0;
    if (ref.scale != 0.0 || can::unit_to_si(s.unit, "speed")) {
      bind_signal(key, ref, kWheels[i], 0.0, "speed");
      continue;
    }
    if (const std::optional<double> angular = can::unit_to_si(s.unit, "angular_rate")) {
      if (!(m.wheel_radius_m > 0.0)) {
        throw ConfigError(key + ": " + ref.message + "." + ref.signal + " is in " + s.unit +
                          "; set vehicle_state.wheel_radius_m");
      }
      factor = *angular * m.wheel_radius_m;
    } else {
      throw ConfigError(key + ": cannot convert unit '" + s.unit + "' of " + ref.message + "." + ref.signal +
                        " to a speed; give a scale [m/s per unit]");
    }
    bind_signal(key, ref, kWheels[i], factor, "speed");
  }
  if (m.yaw_rate.mapped()) bind_signal("vehicle_state.yaw_rate", m.yaw_rate, Quantity::kYawRate, 0.0, "angular_rate");
  if (m.steering_angle.mapped()) {
    bind_signal("vehicle_state.steering_angle", m.steering_angle, Quantity::kSteering, 0.0, "angle");
  }
  if (config_.longitudinal_accel.mapped()) {
    bind_signal("sim_can.longitudinal_accel", config_.longitudinal_accel, Quantity::kLongAccel, 0.0, "acceleration");
  }
  if (config_.lateral_accel.mapped()) {
    bind_signal("sim_can.lateral_accel", config_.lateral_accel, Quantity::kLatAccel, 0.0, "acceleration");
  }
  if (config_.brake_pressure.mapped()) {
    bind_signal("sim_can.brake_pressure", config_.brake_pressure, Quantity::kBrakePressure, 0.0, "pressure");
  }
  if (config_.brake_pressed.mapped()) {
    bind_signal("sim_can.brake_pressed", config_.brake_pressed, Quantity::kBrakePressed, 0.0, "switch");
  }
  if (m.gear.mapped()) {
    bind_signal("vehicle_state.gear", m.gear, Quantity::kGear, 1.0, "gear");
    const can::DbcMessage* msg = nullptr;
    const can::DbcSignal& s = resolve(database_, "vehicle_state.gear", m.gear, msg);
    for (const auto& [label, gear] : m.gear_values) {
      std::optional<std::int64_t> raw;
      for (const auto& [value, name] : s.value_table) {
        if (name == label) raw = value;
      }
      if (!raw) {
        std::int64_t v = 0;
        const auto r = std::from_chars(label.data(), label.data() + label.size(), v);
        if (r.ec != std::errc() || r.ptr != label.data() + label.size()) {
          throw ConfigError("vehicle_state.gear_values." + label + ": not a label of " + m.gear.message + "." +
                            m.gear.signal + " nor a decimal raw value");
        }
        raw = v;
      }
      // The first label of a gear wins (several labels may decode to one gear).
      gear_physical_.emplace(gear, static_cast<double>(*raw) * s.scale + s.offset);
    }
  }
  for (const auto& [name, period] : config_.period_ms) {
    if (database_.find_message(name) == nullptr) throw ConfigError("sim_can.period_ms." + name + ": no such message");
    if (!(period > 0.0)) throw ConfigError("sim_can.period_ms." + name + ": must be > 0");
  }
  for (Outgoing& out : outgoing_) {
    // A message no frame can carry (pseudo message, DLC no CAN length) is a start-up error.
    if (const auto probe = encoder_.encode(*out.message, {}, 0, config_.interface); !probe) {
      throw ConfigError("sim_can: cannot send " + out.message->name + ": " + probe.status().message());
    }
    const auto it = config_.period_ms.find(out.message->name);
    const double ms = it != config_.period_ms.end() ? it->second : config_.default_period_ms;
    out.period_ns = std::max<DurationNs>(1, static_cast<DurationNs>(std::llround(ms * 1e6)));
  }
  // DBC order, so the output does not depend on the mapping's order.
  std::sort(outgoing_.begin(), outgoing_.end(), [](const Outgoing& a, const Outgoing& b) { return a.message->line < b.message->line; });
}

void CanEncoder::bind_signal(const std::string& key, const can::SignalRef& ref, Quantity quantity,
                             double si_per_unit_hint, const char* kind) {
  const can::DbcMessage* msg = nullptr;
  const can::DbcSignal& s = resolve(database_, key, ref, msg);
  double factor = si_per_unit_hint;
  if (factor == 0.0) {
    factor = ref.scale;
    if (factor == 0.0) {
      const std::optional<double> f = extra_unit_to_si(s.unit, kind);
      if (!f) {
        throw ConfigError(key + ": cannot convert unit '" + s.unit + "' of " + ref.message + "." + ref.signal +
                          " to SI; give a scale");
      }
      factor = *f;
    }
  }
  if (ref.invert) factor = -factor;
  auto it = std::find_if(outgoing_.begin(), outgoing_.end(), [&](const Outgoing& o) { return o.message == msg; });
  if (it == outgoing_.end()) {
    outgoing_.push_back(Outgoing{msg, {}, 0, false, 0});
    it = std::prev(outgoing_.end());
  }
  it->bindings.push_back(Binding{quantity, &s, factor});
}

can::CanFrame CanEncoder::encode_message(const Outgoing& out, const VehicleSignals& v, TimestampNs stamp_ns) {
  std::vector<can::SignalValue> values;
  values.reserve(out.bindings.size());
  for (const Binding& b : out.bindings) {
    double si = 0.0;
    switch (b.quantity) {
      case Quantity::kSpeed: si = v.speed_mps; break;
      case Quantity::kWheelFl: si = v.wheel_speed_mps[0]; break;
      case Quantity::kWheelFr: si = v.wheel_speed_mps[1]; break;
      case Quantity::kWheelRl: si = v.wheel_speed_mps[2]; break;
      case Quantity::kWheelRr: si = v.wheel_speed_mps[3]; break;
      case Quantity::kYawRate: si = v.yaw_rate_radps; break;
      case Quantity::kSteering: si = v.steering_wheel_angle_rad; break;
      case Quantity::kLongAccel: si = v.longitudinal_accel_mps2; break;
      case Quantity::kLatAccel: si = v.lateral_accel_mps2; break;
      case Quantity::kBrakePressure: si = v.brake_pressure_bar; break;
      case Quantity::kBrakePressed: si = v.brake_pressed ? 1.0 : 0.0; break;
      case Quantity::kGear: {
        const auto g = gear_physical_.find(v.gear);
        if (g == gear_physical_.end()) {
          ++stats_.gear_not_mapped;
          continue;
        }
        values.push_back({b.signal->name, g->second});
        continue;
      }
    }
    values.push_back({b.signal->name, si / b.si_per_unit});
  }
  // Round half up to the stamp resolution (candump keeps µs).
  const DurationNs q = config_.stamp_resolution_ns;
  const TimestampNs stamp = (stamp_ns >= 0 ? (stamp_ns + q / 2) / q : -((-stamp_ns + q / 2) / q)) * q;
  can::EncodeReport report;
  // The constructor checked that every bound message encodes, so this holds a frame.
  auto frame = encoder_.encode(*out.message, values, stamp, config_.interface, &report);
  ++stats_.frames;
  stats_.signals += report.signals_written;
  stats_.clamped += report.clamped;
  stats_.not_finite += report.not_finite;
  for (const std::string& name : report.clamped_names) ++stats_.clamped_by_signal[out.message->name + "." + name];
  return frame ? std::move(frame).value() : can::CanFrame{};
}

std::vector<can::CanFrame> CanEncoder::encode_all(const VehicleSignals& signals, TimestampNs stamp_ns) {
  std::vector<can::CanFrame> frames;
  frames.reserve(outgoing_.size());
  for (const Outgoing& out : outgoing_) frames.push_back(encode_message(out, signals, stamp_ns));
  return frames;
}

std::vector<can::CanFrame> CanEncoder::poll(const VehicleSignals& signals, TimestampNs now_ns) {
  std::vector<can::CanFrame> frames;
  for (Outgoing& out : outgoing_) {
    if (out.sent && now_ns < out.next_due_ns) continue;
    frames.push_back(encode_message(out, signals, now_ns));
    // Keep the cadence: the next slot after now (a late call does not burst).
    out.next_due_ns = out.sent ? out.next_due_ns + out.period_ns : now_ns + out.period_ns;
    if (out.next_due_ns <= now_ns) out.next_due_ns = now_ns + out.period_ns;
    out.sent = true;
  }
  return frames;
}

std::vector<std::string> CanEncoder::message_names() const {
  std::vector<std::string> names;
  for (const Outgoing& out : outgoing_) names.push_back(out.message->name);
  return names;
}

std::string candump_line(const can::CanFrame& frame) { return can::format_candump_line(frame) + "\n"; }

}  // namespace cooptraj::sim
