#pragma once
/// @file service_notify.hpp
/// systemd's service notifications (sd_notify(3)) for the daemons' Type=notify
/// units: READY=1 once the service is up, WATCHDOG=1 while its main loop runs
/// (when the unit sets WatchdogSec=), STATUS= lines for `systemctl status`, and
/// STOPPING=1 on the way out. Outside systemd (no NOTIFY_SOCKET) every call
/// does nothing, so the programs behave the same when started by hand.

#include <chrono>
#include <string_view>

namespace cooptraj::service {

class ServiceNotifier {
 public:
  /// Reads NOTIFY_SOCKET and the watchdog interval (WATCHDOG_USEC / WATCHDOG_PID) once.
  ServiceNotifier();

  /// True when the process was started with a notification socket.
  [[nodiscard]] bool active() const noexcept { return active_; }
  /// The watchdog interval the unit asked for; zero when there is none.
  [[nodiscard]] std::chrono::microseconds watchdog_interval() const noexcept { return watchdog_; }

  /// The service is up (sources open, DDS entities created).
  void ready(std::string_view status = {});
  /// A one-line status for `systemctl status`.
  void status(std::string_view text);
  /// The main loop is alive: sends WATCHDOG=1 at most every half watchdog
  /// interval (steady clock), so it may be called every loop iteration.
  void alive();
  /// The service is shutting down.
  void stopping();

 private:
  void send(std::string_view message);

  bool active_ = false;
  std::chrono::microseconds watchdog_{0};
  std::chrono::steady_clock::time_point last_ping_{};
};

}  // namespace cooptraj::service
