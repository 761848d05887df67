#pragma once
/// @file http_endpoint.hpp
/// The daemons' health and metrics endpoint (cpp-httplib, Debian's
/// libcpp-httplib): GET /healthz answers 200 "ok" or 503 with the reason,
/// GET /metrics the Prometheus text of the moment. Off unless configured
/// (`metrics.port`); it serves on its own thread and asks the daemon through
/// the two callbacks, which must be thread-safe.

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace cooptraj::service {

/// What /healthz reports.
struct Health {
  bool ok = true;
  std::string text = "ok";  ///< the reason when not ok
};

class HttpEndpoint {
 public:
  struct Handlers {
    std::function<Health()> health;
    std::function<std::string()> metrics;  ///< Prometheus text exposition
  };

  /// Binds `address`:`port` (port 0: a free port, see port()) and starts serving.
  /// @throws cooptraj::IoError naming the address when it cannot bind.
  HttpEndpoint(const std::string& address, std::uint16_t port, Handlers handlers);
  ~HttpEndpoint();
  HttpEndpoint(const HttpEndpoint&) = delete;
  HttpEndpoint& operator=(const HttpEndpoint&) = delete;

  /// The port it listens on.
  [[nodiscard]] std::uint16_t port() const noexcept { return port_; }
  /// "http://address:port".
  [[nodiscard]] std::string url() const;

 private:
  struct Server;
  std::unique_ptr<Server> server_;
  std::string address_;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

/// The latest health and metrics text: the daemon's loop sets them (about once
/// a second), the endpoint's thread reads them. Thread-safe.
class StatusBoard {
 public:
  void set(Health health, std::string metrics);
  [[nodiscard]] Health health() const;
  [[nodiscard]] std::string metrics() const;

 private:
  mutable std::mutex mutex_;
  Health health_;
  std::string metrics_ = "# no snapshot yet\n";
};

/// An endpoint serving `board` on `address`:`port`; nullptr when port is 0 (off).
/// @throws cooptraj::IoError as HttpEndpoint.
[[nodiscard]] std::unique_ptr<HttpEndpoint> serve_status(const std::string& address, int port, const StatusBoard& board);

}  // namespace cooptraj::service
