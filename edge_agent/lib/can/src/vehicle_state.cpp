#include "cooptraj/can/vehicle_state.hpp"

#include <array>
#include <cctype>
#include <numbers>
#include <string>

#include "cooptraj/common/error.hpp"

namespace cooptraj::can {

const config::EnumNames<Gear>& gear_names() {
  static const config::EnumNames<Gear> kNames{{"unknown", Gear::kUnknown},
                                              {"park", Gear::kPark},
                                              {"reverse", Gear::kReverse},
                                              {"neutral", Gear::kNeutral},
                                              {"drive", Gear::kDrive}};
  return kNames;
}

void bind(config::Node& node, SignalRef& ref) {
  // Both optional so an absent field binds as "not mapped"; the mapper checks
  // that a mapped field names both.
  node.optional("message", ref.message);
  node.optional("signal", ref.signal);
  node.optional("scale", ref.scale);
  node.optional("invert", ref.invert);
}

void bind(config::Node& node, VehicleStateConfig& config) {
  node.optional("speed", config.speed);
  node.optional("wheel_speeds", config.wheel_speeds);
  node.optional("wheel_radius_m", config.wheel_radius_m, config::at_least(0.0));
  node.optional("yaw_rate", config.yaw_rate);
  node.optional("steering_angle", config.steering_angle);
  node.optional("steering_ratio", config.steering_ratio, config::greater_than(0.0));
  node.optional("gear", config.gear);
  node.optional("gear_values", config.gear_values, gear_names());
  node.optional("extra_signals", config.extra_signals);
  node.optional("frame_id", config.frame_id);
}

std::optional<double> unit_to_si(std::string_view unit, std::string_view kind) noexcept {
  std::string u;
  for (const char c : unit) {
    if (c != ' ') u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  struct Entry {
    std::string_view kind;
    std::string_view unit;
    double factor;
  };
  constexpr double kDeg = std::numbers::pi / 180.0;
  static constexpr std::array<Entry, 17> kUnits{{
      {"speed", "m/s", 1.0},
      {"speed", "mps", 1.0},
      {"speed", "km/h", 1.0 / 3.6},
      {"speed", "kph", 1.0 / 3.6},
      {"speed", "kmh", 1.0 / 3.6},
      {"speed", "mph", 0.44704},
      {"angular_rate", "rad/s", 1.0},
      {"angular_rate", "rad/sec", 1.0},
      {"angular_rate", "deg/s", kDeg},
      {"angular_rate", "deg/sec", kDeg},
      {"angular_rate", "°/s", kDeg},
      {"angular_rate", "rpm", 2.0 * std::numbers::pi / 60.0},
      {"angle", "rad", 1.0},
      {"angle", "deg", kDeg},
      {"angle", "degree", kDeg},
      {"angle", "degrees", kDeg},
      {"angle", "°", kDeg},
  }};
  for (const Entry& e : kUnits) {
    if (e.kind == kind && e.unit == u) return e.factor;
  }
  return std::nullopt;
}

namespace {

const DbcSignal& resolve(const DbcDatabase& db, const std::string& key, const SignalRef& ref) {
  if (ref.message.empty() || ref.signal.empty()) throw ConfigError(key + ": needs both message and signal");
  const DbcMessage* m = db.find_message(ref.message);
  if (m == nullptr) throw ConfigError(key + ": no message '" + ref.message + "' in " + db.source);
  const DbcSignal* s = m->find_signal(ref.signal);
  if (s == nullptr) throw ConfigError(key + ": message " + ref.message + " has no signal '" + ref.signal + "'");
  return *s;
}

double factor_for(const std::string& key, const SignalRef& ref, const DbcSignal& s, std::string_view kind) {
  double factor = ref.scale;
  if (factor == 0.0) {
    const std::optional<double> f = unit_to_si(s.unit, kind);
    if (!f) {
      throw ConfigError(key + ": cannot convert unit '" + s.unit + "' of " + ref.message + "." + ref.signal +
                        " to SI; give a scale");
    }
    factor = *f;
  }
  return ref.invert ? -factor : factor;
}

}  // namespace

VehicleStateMapper::VehicleStateMapper(const VehicleStateConfig& config, const DbcDatabase& database)
    : config_(config) {
  if (!(config_.steering_ratio > 0.0)) throw ConfigError("vehicle_state.steering_ratio: must be > 0");
  state_.header.frame_id = config_.frame_id;
  if (config_.speed.mapped()) {
    const DbcSignal& s = resolve(database, "vehicle_state.speed", config_.speed);
    targets_.emplace(&s, Target{Field::kSpeed, 0, factor_for("vehicle_state.speed", config_.speed, s, "speed")});
  }
  for (std::size_t i = 0; i < config_.wheel_speeds.size(); ++i) {
    const std::string key = "vehicle_state.wheel_speeds[" + std::to_string(i) + "]";
    const SignalRef& ref = config_.wheel_speeds[i];
    const DbcSignal& s = resolve(database, key, ref);
    double factor = 0.0;
    if (ref.scale != 0.0 || unit_to_si(s.unit, "speed")) {
      factor = factor_for(key, ref, s, "speed");
    } else if (const std::optional<double> angular = unit_to_si(s.unit, "angular_rate")) {
      if (!(config_.wheel_radius_m > 0.0)) {
        throw ConfigError(key + ": " + ref.message + "." + ref.signal + " is in " + s.unit +
                          "; set vehicle_state.wheel_radius_m");
      }
      factor = *angular * config_.wheel_radius_m * (ref.invert ? -1.0 : 1.0);
    } else {
      throw ConfigError(key + ": cannot convert unit '" + s.unit + "' of " + ref.message + "." + ref.signal +
                        " to a speed; give a scale [m/s per unit]");
    }
    targets_.emplace(&s, Target{Field::kWheel, i, factor});
  }
  wheel_mps_.assign(config_.wheel_speeds.size(), std::nullopt);
  if (config_.yaw_rate.mapped()) {
    const DbcSignal& s = resolve(database, "vehicle_state.yaw_rate", config_.yaw_rate);
    targets_.emplace(
        &s, Target{Field::kYawRate, 0, factor_for("vehicle_state.yaw_rate", config_.yaw_rate, s, "angular_rate")});
  }
  if (config_.steering_angle.mapped()) {
    const DbcSignal& s = resolve(database, "vehicle_state.steering_angle", config_.steering_angle);
    const double f = factor_for("vehicle_state.steering_angle", config_.steering_angle, s, "angle");
    targets_.emplace(&s, Target{Field::kSteering, 0, f / config_.steering_ratio});
  }
  if (config_.gear.mapped()) {
    const DbcSignal& s = resolve(database, "vehicle_state.gear", config_.gear);
    targets_.emplace(&s, Target{Field::kGear, 0, 1.0});
  }
  for (std::size_t i = 0; i < config_.extra_signals.size(); ++i) {
    const std::string& name = config_.extra_signals[i];
    const std::string key = "vehicle_state.extra_signals[" + std::to_string(i) + "]";
    const std::size_t dot = name.find('.');
    if (dot == std::string::npos) throw ConfigError(key + ": expected 'Message.Signal', got '" + name + "'");
    const SignalRef ref{name.substr(0, dot), name.substr(dot + 1), 1.0, false};
    const DbcSignal& s = resolve(database, key, ref);
    targets_.emplace(&s, Target{Field::kExtra, i, 1.0});
    state_.signals.push_back({name, 0.0});
  }
}

bool VehicleStateMapper::update(const DecodedMessage& message, std::optional<TimestampNs> sensor_stamp_ns,
                                TimestampNs receive_stamp_ns) {
  bool changed = false;
  bool wheel_changed = false;
  for (const DecodedSignal& d : message.signals) {
    const auto [first, last] = targets_.equal_range(d.signal);
    for (auto it = first; it != last; ++it) {
      const Target& t = it->second;
      const double si = d.value * t.factor;
      switch (t.field) {
        case Field::kSpeed:
          state_.speed_mps = si;
          speed_seen_ = true;
          break;
        case Field::kWheel:
          wheel_mps_[t.index] = si;
          wheel_changed = true;
          break;
        case Field::kYawRate: state_.yaw_rate = si; break;
        case Field::kSteering: state_.steering_angle = si; break;
        case Field::kGear: {
          auto g = config_.gear_values.find(std::string(d.label));
          if (d.label.empty() || g == config_.gear_values.end()) {
            g = config_.gear_values.find(std::to_string(raw_to_integer(*d.signal, d.raw_bits)));
          }
          state_.gear = g == config_.gear_values.end() ? Gear::kUnknown : g->second;
          break;
        }
        case Field::kExtra: state_.signals[t.index].value = d.value; break;
      }
      changed = true;
    }
  }
  if (wheel_changed && !config_.speed.mapped()) {
    double sum = 0.0;
    std::size_t n = 0;
    for (const std::optional<double>& w : wheel_mps_) {
      if (w) {
        sum += *w;
        ++n;
      }
    }
    if (n == wheel_mps_.size() && n > 0) {  // only once every wheel was seen
      state_.speed_mps = sum / static_cast<double>(n);
      speed_seen_ = true;
    }
  }
  if (changed) {
    state_.header.sensor_stamp_ns = sensor_stamp_ns.value_or(0);
    state_.header.receive_stamp_ns = receive_stamp_ns;
  }
  return changed;
}

bool VehicleStateMapper::has_speed() const noexcept { return speed_seen_; }

}  // namespace cooptraj::can
