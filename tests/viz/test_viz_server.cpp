// The live view's Foxglove WebSocket server against a real WebSocket client
// (websocketpp) on loopback: serverInfo and advertise on connect, subscribe,
// MessageData frames (opcode, subscription id, timestamp, JSON), the latched
// map for a late subscriber, unsubscribe, refusal of other subprotocols, and
// the page over plain HTTP. C++17, like the server unit (websocketpp 0.8).

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include "viz_server.hpp"

namespace cooptraj::fusion {
namespace {

using Client = websocketpp::client<websocketpp::config::asio_client>;

/// A WebSocket client on its own thread, collecting what arrives.
class TestClient {
 public:
  explicit TestClient(std::uint16_t port, const std::string& subprotocol = "foxglove.websocket.v1") {
    client_.clear_access_channels(websocketpp::log::alevel::all);
    client_.clear_error_channels(websocketpp::log::elevel::all);
    client_.init_asio();
    client_.set_open_handler([this](websocketpp::connection_hdl) { notify([&] { open_ = true; }); });
    client_.set_fail_handler([this](websocketpp::connection_hdl) { notify([&] { failed_ = true; }); });
    client_.set_close_handler([this](websocketpp::connection_hdl) { notify([&] { closed_ = true; }); });
    client_.set_message_handler([this](websocketpp::connection_hdl, Client::message_ptr m) {
      notify([&] { messages_.push_back({m->get_opcode() == websocketpp::frame::opcode::binary, m->get_payload()}); });
    });
    websocketpp::lib::error_code ec;
    connection_ = client_.get_connection("ws://127.0.0.1:" + std::to_string(port) + "/", ec);
    if (!subprotocol.empty()) connection_->add_subprotocol(subprotocol, ec);
    client_.connect(connection_);
    thread_ = std::thread([this] { client_.run(); });
  }
  ~TestClient() {
    websocketpp::lib::error_code ec;
    if (open_) client_.close(connection_->get_handle(), websocketpp::close::status::normal, "", ec);
    client_.stop();
    thread_.join();
  }
  bool wait_open() { return wait([&] { return open_ || failed_; }) && open_; }
  bool failed() { return wait([&] { return failed_ || open_; }) && failed_; }
  void send(const std::string& text) {
    websocketpp::lib::error_code ec;
    client_.send(connection_->get_handle(), text, websocketpp::frame::opcode::text, ec);
  }
  /// The next message (binary?, payload), or nullopt after 5 s.
  std::optional<std::pair<bool, std::string>> next() {
    std::unique_lock lock(mutex_);
    if (!cv_.wait_for(lock, std::chrono::seconds(5), [&] { return !messages_.empty(); })) return std::nullopt;
    auto m = messages_.front();
    messages_.pop_front();
    return m;
  }

 private:
  template <typename F>
  void notify(F f) {
    {
      std::lock_guard lock(mutex_);
      f();
    }
    cv_.notify_all();
  }
  template <typename P>
  bool wait(P p) {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, std::chrono::seconds(5), p);
  }

  Client client_;
  Client::connection_ptr connection_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool open_ = false, failed_ = false, closed_ = false;
  std::deque<std::pair<bool, std::string>> messages_;
};

std::vector<VizChannel> test_channels() {
  return {{1, "/tracks", "foxglove.SceneUpdate", "{}", false}, {3, "/map", "foxglove.SceneUpdate", "{}", true}};
}

/// Subscription id, timestamp and JSON of a MessageData frame.
struct Data {
  std::uint32_t subscription = 0;
  std::uint64_t stamp = 0;
  std::string json;
};
Data parse_data(const std::string& frame) {
  EXPECT_GE(frame.size(), 13u);
  EXPECT_EQ(static_cast<unsigned char>(frame[0]), 0x01);
  Data d;
  for (int i = 0; i < 4; ++i) d.subscription |= static_cast<std::uint32_t>(static_cast<unsigned char>(frame[1 + i])) << (8 * i);
  for (int i = 0; i < 8; ++i) d.stamp |= static_cast<std::uint64_t>(static_cast<unsigned char>(frame[5 + i])) << (8 * i);
  d.json = frame.substr(13);
  return d;
}

TEST(VizServer, AdvertisesSubscribesAndSendsMessageDataFrames) {
  VizServer server("127.0.0.1", 0, test_channels(), "<html>page</html>");
  ASSERT_GT(server.port(), 0);
  server.publish(3, 7, R"({"map":true})");  // latched before anyone listens
  TestClient client(server.port());
  ASSERT_TRUE(client.wait_open());
  const auto info = client.next();
  ASSERT_TRUE(info && !info->first);
  EXPECT_EQ(nlohmann::json::parse(info->second)["op"], "serverInfo");
  EXPECT_EQ(nlohmann::json::parse(info->second)["supportedEncodings"][0], "json");
  const auto advertise = client.next();
  ASSERT_TRUE(advertise && !advertise->first);
  const auto a = nlohmann::json::parse(advertise->second);
  EXPECT_EQ(a["op"], "advertise");
  ASSERT_EQ(a["channels"].size(), 2u);
  EXPECT_EQ(a["channels"][0]["topic"], "/tracks");
  EXPECT_EQ(a["channels"][0]["encoding"], "json");
  EXPECT_EQ(a["channels"][0]["schemaEncoding"], "jsonschema");

  // Subscribing to the latched map gives its last message at once.
  client.send(R"({"op":"subscribe","subscriptions":[{"id":40,"channelId":3},{"id":41,"channelId":1}]})");
  const auto map = client.next();
  ASSERT_TRUE(map && map->first);
  const Data m = parse_data(map->second);
  EXPECT_EQ(m.subscription, 40u);
  EXPECT_EQ(m.stamp, 7u);
  EXPECT_EQ(m.json, R"({"map":true})");
  // Wait until the server has the subscriptions, then publish.
  for (int i = 0; i < 200 && server.counters().messages_sent < 3; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  server.publish(1, 1'800'000'000'123'456'789LL, R"({"entities":[]})");
  const auto tracks = client.next();
  ASSERT_TRUE(tracks && tracks->first);
  const Data t = parse_data(tracks->second);
  EXPECT_EQ(t.subscription, 41u);
  EXPECT_EQ(t.stamp, 1'800'000'000'123'456'789ULL);
  EXPECT_EQ(t.json, R"({"entities":[]})");

  // Unsubscribed: nothing more on that channel; garbage from a client is ignored.
  client.send(R"({"op":"unsubscribe","subscriptionIds":[41]})");
  client.send("not json");
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  server.publish(1, 2, R"({"entities":[1]})");
  server.publish(3, 3, R"({"map":2})");
  const auto after = client.next();
  ASSERT_TRUE(after && after->first);
  EXPECT_EQ(parse_data(after->second).subscription, 40u) << "only the map subscription is left";
  EXPECT_EQ(server.counters().connections, 1u);
}

TEST(VizServer, RefusesOtherSubprotocolsAndServesThePageOverHttp) {
  VizServer server("127.0.0.1", 0, test_channels(), "<html>the page</html>");
  {
    TestClient wrong(server.port(), "something.else");
    EXPECT_TRUE(wrong.failed());
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(server.port());
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const std::string request = "GET / HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
  ASSERT_EQ(::send(fd, request.data(), request.size(), 0), static_cast<ssize_t>(request.size()));
  std::string response;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;) response.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  EXPECT_EQ(response.rfind("HTTP/1.1 200", 0), 0u) << response;
  EXPECT_NE(response.find("text/html"), std::string::npos);
  EXPECT_NE(response.find("<html>the page</html>"), std::string::npos);
}

TEST(VizServer, AnAddressInUseIsOneClearError) {
  VizServer first("127.0.0.1", 0, test_channels(), "");
  try {
    VizServer second("127.0.0.1", first.port(), test_channels(), "");
    ADD_FAILURE() << "second server on the same port";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace cooptraj::fusion
