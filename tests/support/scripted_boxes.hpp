#pragma once
// What scripted agents in the system tests send: a car's box in the sensor
// frame, and the wall clock their stamps come from.

#include <chrono>

#include "cooptraj/common/messages.hpp"
#include "cooptraj/common/time.hpp"

namespace cooptraj::testing {

/// Now on the system clock [ns since the Unix epoch].
inline TimestampNs wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

/// A confidently detected 4.5 x 1.8 x 1.5 m car at (x, y) in the sensor frame.
inline DetectedBox scripted_car(double x_m, double y_m) {
  DetectedBox b;
  b.center_x = x_m;
  b.center_y = y_m;
  b.center_z = -1.0;
  b.length = 4.5;
  b.width = 1.8;
  b.height = 1.5;
  b.score = 0.9F;
  b.class_label = ObjectClass::kCar;
  b.point_count = 200;
  b.position_covariance = {0.01, 0, 0, 0, 0.01, 0, 0, 0, 0.01};
  return b;
}

}  // namespace cooptraj::testing
