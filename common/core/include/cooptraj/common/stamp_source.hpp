#pragma once
/// @file stamp_source.hpp
/// Which stamp a sample's output carries — the device's (sensor) stamp or the
/// host's receive stamp — shared by the drivers that have both (CAN, cameras).

#include <cstdint>
#include <optional>
#include <string_view>

#include "cooptraj/common/time.hpp"

namespace cooptraj {

/// Which stamp a sample's output carries.
enum class StampSource : std::uint8_t {
  kReceive = 0,           ///< always the receive stamp (the host clock when the sample was read)
  kSensor = 1,            ///< the device / file stamp; samples without one are rejected
  kSensorElseReceive = 2  ///< the device stamp where there is one, else the receive stamp
};

/// "receive", "sensor", "sensor_else_receive".
const char* to_string(StampSource s) noexcept;
/// Parses a StampSource name; false (and `out` untouched) for an unknown name.
bool parse_stamp_source(std::string_view name, StampSource& out) noexcept;

/// The stamp `policy` selects for a sample, or nullopt when it asks for a
/// sensor stamp the sample does not have.
[[nodiscard]] std::optional<TimestampNs> select_stamp(StampSource policy, std::optional<TimestampNs> sensor_stamp_ns,
                                                      TimestampNs receive_stamp_ns) noexcept;

}  // namespace cooptraj
