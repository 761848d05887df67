// systemd service notifications through libsystemd (see service_notify.hpp).

#include "cooptraj/service/service_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdint>
#include <cstdlib>
#include <string>

namespace cooptraj::service {

ServiceNotifier::ServiceNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  active_ = socket != nullptr && *socket != '\0';
  std::uint64_t usec = 0;
  if (active_ && sd_watchdog_enabled(0, &usec) > 0) watchdog_ = std::chrono::microseconds(usec);
}

void ServiceNotifier::send(std::string_view message) {
  if (!active_) return;
  const std::string text(message);
  (void)sd_notify(0, text.c_str());  // a failed notification must not stop the service
}

void ServiceNotifier::ready(std::string_view status) {
  send(status.empty() ? std::string("READY=1") : "READY=1\nSTATUS=" + std::string(status));
  last_ping_ = std::chrono::steady_clock::now();
  if (watchdog_.count() > 0) send("WATCHDOG=1");
}

void ServiceNotifier::status(std::string_view text) { send("STATUS=" + std::string(text)); }

void ServiceNotifier::alive() {
  if (!active_ || watchdog_.count() == 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ping_ < watchdog_ / 2) return;
  last_ping_ = now;
  send("WATCHDOG=1");
}

void ServiceNotifier::stopping() { send("STOPPING=1"); }

}  // namespace cooptraj::service
