// Health and metrics over HTTP (see http_endpoint.hpp).

#include "cooptraj/service/http_endpoint.hpp"

#include <httplib.h>

#include <sys/socket.h>

#include <chrono>
#include <exception>
#include <utility>

#include "cooptraj/common/error.hpp"

namespace cooptraj::service {

struct HttpEndpoint::Server {
  httplib::Server http;
  Handlers handlers;
};

HttpEndpoint::HttpEndpoint(const std::string& address, std::uint16_t port, Handlers handlers)
    : server_(std::make_unique<Server>()), address_(address) {
  server_->handlers = std::move(handlers);
  Server* s = server_.get();
  s->http.Get("/healthz", [s](const httplib::Request&, httplib::Response& res) {
    Health h;
    try {
      if (s->handlers.health) h = s->handlers.health();
    } catch (const std::exception& e) {
      h = {false, std::string("health check failed: ") + e.what()};
    }
    res.status = h.ok ? 200 : 503;
    res.set_content(h.text + "\n", "text/plain; charset=utf-8");
  });
  s->http.Get("/metrics", [s](const httplib::Request&, httplib::Response& res) {
    try {
      res.set_content(s->handlers.metrics ? s->handlers.metrics() : std::string(),
                      "text/plain; version=0.0.4; charset=utf-8");
    } catch (const std::exception& e) {
      res.status = 500;
      res.set_content(std::string("metrics failed: ") + e.what() + "\n", "text/plain; charset=utf-8");
    }
  });
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second daemon on the same port
  // would share it silently instead of failing.
  s->http.set_socket_options([](socket_t sock) {
    const int yes = 1;
    (void)::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const int bound = port == 0 ? s->http.bind_to_any_port(address) : (s->http.bind_to_port(address, port) ? port : -1);
  if (bound <= 0) {
    throw IoError("metrics: cannot listen on " + address + ":" + std::to_string(port) +
                  " (address not local, or the port is taken)");
  }
  port_ = static_cast<std::uint16_t>(bound);
  thread_ = std::thread([s] { s->http.listen_after_bind(); });
  // stop() before the loop runs would be lost and the destructor would wait forever.
  while (!s->http.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

HttpEndpoint::~HttpEndpoint() {
  server_->http.stop();
  if (thread_.joinable()) thread_.join();
}

std::string HttpEndpoint::url() const { return "http://" + address_ + ":" + std::to_string(port_); }

void StatusBoard::set(Health health, std::string metrics) {
  std::lock_guard lock(mutex_);
  health_ = std::move(health);
  metrics_ = std::move(metrics);
}

Health StatusBoard::health() const {
  std::lock_guard lock(mutex_);
  return health_;
}

std::string StatusBoard::metrics() const {
  std::lock_guard lock(mutex_);
  return metrics_;
}

std::unique_ptr<HttpEndpoint> serve_status(const std::string& address, int port, const StatusBoard& board) {
  if (port == 0) return nullptr;
  return std::make_unique<HttpEndpoint>(address, static_cast<std::uint16_t>(port),
                                        HttpEndpoint::Handlers{.health = [&board] { return board.health(); },
                                                               .metrics = [&board] { return board.metrics(); }});
}

}  // namespace cooptraj::service
