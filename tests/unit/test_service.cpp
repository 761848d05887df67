// The daemons' service integration: Prometheus text, the duration histogram,
// the /healthz + /metrics endpoint over a real loopback socket, and the
// systemd notifier outside systemd.

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <string>

#include "cooptraj/common/error.hpp"
#include "cooptraj/service/http_endpoint.hpp"
#include "cooptraj/service/metrics_text.hpp"
#include "cooptraj/service/service_notify.hpp"

namespace cooptraj::service {
namespace {

/// GET `path` from 127.0.0.1:`port`; the whole response (status line, headers, body).
std::string http_get(std::uint16_t port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return {};
  }
  const std::string request = "GET " + path + " HTTP/1.0\r\nHost: localhost\r\n\r\n";
  (void)::send(fd, request.data(), request.size(), 0);
  std::string response;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) response.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  return response;
}

TEST(MetricsText, WritesFamiliesWithHelpTypeAndEscapedLabels) {
  MetricsText m;
  m.family("cooptraj_frames_received_total", "counter", "Frames received\nper agent");
  m.sample({{"agent", "cav1"}}, 600);
  m.sample({{"agent", "we\"ird\\name"}}, 1);
  m.family("cooptraj_tracks", "gauge", "Tracks");
  m.sample({}, 12.5);
  EXPECT_EQ(m.text(),
            "# HELP cooptraj_frames_received_total Frames received\\nper agent\n"
            "# TYPE cooptraj_frames_received_total counter\n"
            "cooptraj_frames_received_total{agent=\"cav1\"} 600\n"
            "cooptraj_frames_received_total{agent=\"we\\\"ird\\\\name\"} 1\n"
            "# HELP cooptraj_tracks Tracks\n"
            "# TYPE cooptraj_tracks gauge\n"
            "cooptraj_tracks 12.5\n");
}

TEST(MetricsText, NeverWritesAnInvalidNameOrValue) {
  MetricsText m;
  m.family("9bad-name", "gauge", "x");
  m.sample({}, 1);  // belongs to the skipped family
  m.family("ok", "gauge", "y");
  m.sample({{"bad label", "v"}, {"good", "w"}}, std::numeric_limits<double>::quiet_NaN());
  m.sample({{"__reserved", "v"}}, std::numeric_limits<double>::infinity());
  EXPECT_EQ(m.text(), "# invalid metric name skipped\n# HELP ok y\n# TYPE ok gauge\nok{good=\"w\"} NaN\nok +Inf\n");
  EXPECT_TRUE(MetricsText::valid_name("a:b_c9"));
  EXPECT_FALSE(MetricsText::valid_name(""));
}

TEST(DurationHistogram, CountsCumulativelyWithSumAndInfinity) {
  DurationHistogram h;
  h.observe(0.0003);  // first bucket (0.5 ms)
  h.observe(0.003);   // 5 ms bucket
  h.observe(0.003);
  h.observe(60.0);    // above every bound
  h.observe(-1.0);    // not a duration: ignored
  const HistogramSnapshot s = h.snapshot();
  ASSERT_EQ(s.cumulative.size(), s.upper_bounds.size() + 1);
  EXPECT_EQ(s.cumulative.front(), 1U);
  EXPECT_EQ(s.cumulative[3], 3U);  // <= 5 ms
  EXPECT_EQ(s.cumulative[s.upper_bounds.size() - 1], 3U);
  EXPECT_EQ(s.cumulative.back(), 4U);
  EXPECT_EQ(s.count, 4U);
  EXPECT_NEAR(s.sum, 60.0063, 1e-6);
  MetricsText m;
  m.histogram("cooptraj_tick_duration_seconds", "Tick", s);
  EXPECT_NE(m.text().find("cooptraj_tick_duration_seconds_bucket{le=\"0.0050000000000000001\"} 3\n"), std::string::npos)
      << m.text();
  EXPECT_NE(m.text().find("cooptraj_tick_duration_seconds_bucket{le=\"+Inf\"} 4\n"), std::string::npos);
  EXPECT_NE(m.text().find("cooptraj_tick_duration_seconds_count 4\n"), std::string::npos);
}

TEST(HttpEndpoint, ServesHealthAndMetricsOnLoopback) {
  std::atomic<bool> healthy{true};
  HttpEndpoint endpoint("127.0.0.1", 0,
                        {.health = [&] { return healthy ? Health{} : Health{false, "agent cav1: every frame rejected"}; },
                         .metrics = [] { return std::string("cooptraj_up 1\n"); }});
  ASSERT_GT(endpoint.port(), 0);
  EXPECT_EQ(endpoint.url(), "http://127.0.0.1:" + std::to_string(endpoint.port()));
  std::string r = http_get(endpoint.port(), "/healthz");
  EXPECT_EQ(r.rfind("HTTP/1.1 200", 0), 0U) << r;
  EXPECT_NE(r.find("\r\n\r\nok\n"), std::string::npos) << r;
  healthy = false;
  r = http_get(endpoint.port(), "/healthz");
  EXPECT_EQ(r.rfind("HTTP/1.1 503", 0), 0U) << r;
  EXPECT_NE(r.find("every frame rejected"), std::string::npos) << r;
  r = http_get(endpoint.port(), "/metrics");
  EXPECT_EQ(r.rfind("HTTP/1.1 200", 0), 0U) << r;
  EXPECT_NE(r.find("text/plain; version=0.0.4"), std::string::npos) << r;
  EXPECT_NE(r.find("cooptraj_up 1\n"), std::string::npos) << r;
  EXPECT_EQ(http_get(endpoint.port(), "/nothing").rfind("HTTP/1.1 404", 0), 0U);
}

TEST(HttpEndpoint, ATakenPortIsOneErrorNamingIt) {
  HttpEndpoint first("127.0.0.1", 0, {});
  try {
    HttpEndpoint second("127.0.0.1", first.port(), {});
    FAIL() << "bound a taken port";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(first.port())), std::string::npos) << e.what();
  }
}

/// A TCP port free at the moment of the call.
std::uint16_t free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

TEST(StatusBoard, IsServedAsItWasLastSetAndPortZeroServesNothing) {
  StatusBoard board;
  EXPECT_EQ(serve_status("127.0.0.1", 0, board), nullptr);
  const std::uint16_t port = free_port();
  const auto endpoint = serve_status("127.0.0.1", port, board);
  ASSERT_NE(endpoint, nullptr);
  EXPECT_EQ(endpoint->port(), port);
  EXPECT_NE(http_get(port, "/metrics").find("# no snapshot yet"), std::string::npos);
  board.set({false, "starting"}, "cooptraj_up 0\n");
  EXPECT_NE(http_get(port, "/healthz").find("503"), std::string::npos);
  EXPECT_NE(http_get(port, "/metrics").find("cooptraj_up 0\n"), std::string::npos);
  board.set({}, "cooptraj_up 1\n");
  EXPECT_EQ(http_get(port, "/healthz").rfind("HTTP/1.1 200", 0), 0U);
  EXPECT_NE(http_get(port, "/metrics").find("cooptraj_up 1\n"), std::string::npos);
}

TEST(ServiceNotifier, DoesNothingOutsideSystemd) {
  ::unsetenv("NOTIFY_SOCKET");
  ServiceNotifier n;
  EXPECT_FALSE(n.active());
  EXPECT_EQ(n.watchdog_interval().count(), 0);
  n.ready("x");  // no socket: nothing sent, nothing thrown
  n.alive();
  n.stopping();
}

}  // namespace
}  // namespace cooptraj::service
