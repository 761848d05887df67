#include "cooptraj/common/clock.hpp"

#include <chrono>

namespace cooptraj {

TimestampNs SystemClock::now_ns() const {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace cooptraj
