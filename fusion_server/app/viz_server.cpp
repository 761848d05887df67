// The Foxglove WebSocket server (see viz_server.hpp), on websocketpp + Boost.Asio.
// C++17 translation unit: websocketpp 0.8 does not compile as C++20.

#include "viz_server.hpp"

#include <atomic>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <thread>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace cooptraj::fusion {

namespace {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr std::size_t kMaxBufferedBytes = 8u << 20;

using Server = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;

std::string message_data(std::uint32_t subscription, std::int64_t stamp_ns, const std::string& json) {
  std::string out(13 + json.size(), '\0');
  out[0] = 0x01;
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xff);
  const auto t = static_cast<std::uint64_t>(stamp_ns);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<char>((t >> (8 * i)) & 0xff);
  std::copy(json.begin(), json.end(), out.begin() + 13);
  return out;
}

}  // namespace

struct VizServer::Impl {
  Server server;
  std::thread thread;
  std::vector<VizChannel> channels;
  std::string page;
  std::uint16_t port = 0;
  mutable std::mutex mutex;  // clients, latched, counters
  std::map<Handle, std::map<std::uint32_t, std::uint32_t>, std::owner_less<Handle>> clients;  // sub id -> channel
  std::map<std::uint32_t, std::pair<std::int64_t, std::string>> latched;
  VizCounters counters;

  const VizChannel* channel(std::uint32_t id) const {
    for (const VizChannel& c : channels) {
      if (c.id == id) return &c;
    }
    return nullptr;
  }

  // Caller holds the mutex.
  void send_locked(const Handle& h, const std::string& payload, websocketpp::frame::opcode::value op) {
    websocketpp::lib::error_code ec;
    Server::connection_ptr con = server.get_con_from_hdl(h, ec);
    if (ec || !con) return;
    if (con->get_buffered_amount() > kMaxBufferedBytes) {
      ++counters.messages_dropped;
      return;
    }
    server.send(h, payload, op, ec);
    if (!ec) ++counters.messages_sent;
  }

  void on_open(const Handle& h) {
    nlohmann::json info = {{"op", "serverInfo"},
                           {"name", "cooptraj fusion_server"},
                           {"capabilities", nlohmann::json::array()},
                           {"supportedEncodings", {"json"}},
                           {"metadata", nlohmann::json::object()},
                           {"sessionId", std::to_string(reinterpret_cast<std::uintptr_t>(h.lock().get()))}};
    nlohmann::json advertise = {{"op", "advertise"}, {"channels", nlohmann::json::array()}};
    for (const VizChannel& c : channels) {
      advertise["channels"].push_back({{"id", c.id},
                                       {"topic", c.topic},
                                       {"encoding", "json"},
                                       {"schemaName", c.schema_name},
                                       {"schema", c.schema},
                                       {"schemaEncoding", "jsonschema"}});
    }
    std::lock_guard lock(mutex);
    clients.emplace(h, std::map<std::uint32_t, std::uint32_t>{});
    ++counters.connections;
    send_locked(h, info.dump(), websocketpp::frame::opcode::text);
    send_locked(h, advertise.dump(), websocketpp::frame::opcode::text);
  }

  void on_message(const Handle& h, const Server::message_ptr& message) {
    if (message->get_opcode() != websocketpp::frame::opcode::text) return;
    const nlohmann::json m = nlohmann::json::parse(message->get_payload(), nullptr, false);
    if (!m.is_object() || !m.contains("op") || !m["op"].is_string()) return;  // not a client message: ignored
    std::lock_guard lock(mutex);
    auto client = clients.find(h);
    if (client == clients.end()) return;
    const std::string op = m["op"];
    if (op == "subscribe" && m.contains("subscriptions") && m["subscriptions"].is_array()) {
      for (const auto& s : m["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned()) {
          continue;
        }
        const auto sub = s["id"].get<std::uint32_t>();
        const auto ch = s["channelId"].get<std::uint32_t>();
        if (channel(ch) == nullptr) continue;
        client->second[sub] = ch;
        const auto last = latched.find(ch);
        if (last != latched.end()) {
          send_locked(h, message_data(sub, last->second.first, last->second.second), websocketpp::frame::opcode::binary);
        }
      }
    } else if (op == "unsubscribe" && m.contains("subscriptionIds") && m["subscriptionIds"].is_array()) {
      for (const auto& id : m["subscriptionIds"]) {
        if (id.is_number_unsigned()) client->second.erase(id.get<std::uint32_t>());
      }
    }
  }

  void on_http(const Handle& h) {
    Server::connection_ptr con = server.get_con_from_hdl(h);
    const std::string resource = con->get_resource();
    if (resource == "/" || resource == "/index.html") {
      con->set_status(websocketpp::http::status_code::ok);
      con->append_header("Content-Type", "text/html; charset=utf-8");
      con->set_body(page);
    } else {
      con->set_status(websocketpp::http::status_code::not_found);
      con->set_body("not found\n");
    }
  }

  bool on_validate(const Handle& h) {
    Server::connection_ptr con = server.get_con_from_hdl(h);
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    return false;  // Foxglove's protocol only
  }
};

VizServer::VizServer(const std::string& address, std::uint16_t port, std::vector<VizChannel> channels,
                     std::string page_html)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.channels = std::move(channels);
  s.page = std::move(page_html);
  s.server.clear_access_channels(websocketpp::log::alevel::all);
  s.server.clear_error_channels(websocketpp::log::elevel::all);
  s.server.init_asio();
  s.server.set_reuse_addr(true);
  s.server.set_validate_handler([&s](Handle h) { return s.on_validate(h); });
  s.server.set_open_handler([&s](Handle h) { s.on_open(h); });
  s.server.set_close_handler([&s](Handle h) {
    std::lock_guard lock(s.mutex);
    s.clients.erase(h);
  });
  s.server.set_fail_handler([&s](Handle h) {
    std::lock_guard lock(s.mutex);
    s.clients.erase(h);
  });
  s.server.set_message_handler([&s](Handle h, Server::message_ptr m) { s.on_message(h, m); });
  s.server.set_http_handler([&s](Handle h) { s.on_http(h); });
  websocketpp::lib::error_code ec;
  websocketpp::lib::asio::error_code asio_ec;
  const auto ip = websocketpp::lib::asio::ip::make_address(address, asio_ec);
  if (asio_ec) throw std::runtime_error("viz: '" + address + "' is not an IP address: " + asio_ec.message());
  s.server.listen(websocketpp::lib::asio::ip::tcp::endpoint(ip, port), ec);
  if (!ec) s.server.start_accept(ec);
  if (ec) {
    throw std::runtime_error("viz: cannot listen on " + address + ":" + std::to_string(port) + ": " + ec.message());
  }
  s.port = s.server.get_local_endpoint(asio_ec).port();
  s.thread = std::thread([&s] { s.server.run(); });
}

VizServer::~VizServer() {
  Impl& s = *impl_;
  // The acceptor and the connections are asio objects, not thread-safe: they are closed on the server's own
  // thread (ThreadSanitizer: stop_listening called here raced the accept pending on that thread).
  websocketpp::lib::asio::post(s.server.get_io_service(), [&s] {
    websocketpp::lib::error_code ec;
    s.server.stop_listening(ec);
    {
      std::lock_guard lock(s.mutex);
      for (const auto& [h, subs] : s.clients) s.server.close(h, websocketpp::close::status::going_away, "bye", ec);
    }
    s.server.stop();
  });
  if (s.thread.joinable()) s.thread.join();
}

std::uint16_t VizServer::port() const noexcept { return impl_->port; }

void VizServer::publish(std::uint32_t channel, std::int64_t stamp_ns, std::string json) {
  Impl& s = *impl_;
  std::lock_guard lock(s.mutex);
  for (auto& [h, subs] : s.clients) {
    for (const auto& [sub, ch] : subs) {
      if (ch == channel) s.send_locked(h, message_data(sub, stamp_ns, json), websocketpp::frame::opcode::binary);
    }
  }
  const VizChannel* c = s.channel(channel);
  if (c != nullptr && c->latched) s.latched[channel] = {stamp_ns, std::move(json)};
}

bool VizServer::subscribed(std::uint32_t channel) const {
  std::lock_guard lock(impl_->mutex);
  for (const auto& [h, subs] : impl_->clients) {
    for (const auto& [sub, ch] : subs) {
      if (ch == channel) return true;
    }
  }
  return false;
}

VizCounters VizServer::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace cooptraj::fusion
