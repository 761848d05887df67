#include "cooptraj/common/stamp_source.hpp"

namespace cooptraj {

const char* to_string(StampSource s) noexcept {
  switch (s) {
    case StampSource::kReceive: return "receive";
    case StampSource::kSensor: return "sensor";
    case StampSource::kSensorElseReceive: return "sensor_else_receive";
  }
  return "receive";
}

bool parse_stamp_source(std::string_view name, StampSource& out) noexcept {
  for (const StampSource s : {StampSource::kReceive, StampSource::kSensor, StampSource::kSensorElseReceive}) {
    if (name == to_string(s)) {
      out = s;
      return true;
    }
  }
  return false;
}

std::optional<TimestampNs> select_stamp(StampSource policy, std::optional<TimestampNs> sensor_stamp_ns,
                                        TimestampNs receive_stamp_ns) noexcept {
  switch (policy) {
    case StampSource::kReceive: return receive_stamp_ns;
    case StampSource::kSensor: return sensor_stamp_ns;
    case StampSource::kSensorElseReceive: return sensor_stamp_ns.value_or(receive_stamp_ns);
  }
  return receive_stamp_ns;
}

}  // namespace cooptraj
