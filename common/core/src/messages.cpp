#include "cooptraj/common/messages.hpp"

namespace cooptraj {

const char* to_string(ObjectClass c) noexcept {
  switch (c) {
    case ObjectClass::kUnknown: return "unknown";
    case ObjectClass::kCar: return "car";
    case ObjectClass::kTruck: return "truck";
    case ObjectClass::kPedestrian: return "pedestrian";
    case ObjectClass::kCyclist: return "cyclist";
  }
  return "unknown";
}

bool parse_object_class(std::string_view name, ObjectClass& out) noexcept {
  for (const ObjectClass c : {ObjectClass::kUnknown, ObjectClass::kCar, ObjectClass::kTruck, ObjectClass::kPedestrian,
                              ObjectClass::kCyclist}) {
    if (name == to_string(c)) {
      out = c;
      return true;
    }
  }
  return false;
}

const char* to_string(Health h) noexcept {
  switch (h) {
    case Health::kOk: return "ok";
    case Health::kDegraded: return "degraded";
    case Health::kError: return "error";
    case Health::kStale: return "stale";
  }
  return "unknown";
}

const char* to_string(AgentKind k) noexcept {
  switch (k) {
    case AgentKind::kUnknown: return "unknown";
    case AgentKind::kCav: return "cav";
    case AgentKind::kRsu: return "rsu";
    case AgentKind::kServer: return "server";
  }
  return "unknown";
}

}  // namespace cooptraj
