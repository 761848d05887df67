#pragma once
/// @file viz_server.hpp
/// A Foxglove WebSocket server (protocol "foxglove.websocket.v1", JSON
/// encoding): Foxglove Studio ("Open connection" -> ws://HOST:PORT) and the
/// built-in page at http://HOST:PORT/ subscribe to the channels the server
/// advertises and receive each published message as a binary MessageData
/// frame (opcode 0x01, subscription id u32 LE, timestamp ns u64 LE, JSON).
/// Runs its own network thread; publish() may be called from any thread.
/// Compiled as C++17 (websocketpp 0.8 is not C++20): this header uses no
/// project header. Slow clients are not waited for: a message is dropped for a client whose
/// send buffer holds more than 8 MiB.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace cooptraj::fusion {

/// One advertised channel.
struct VizChannel {
  std::uint32_t id = 0;
  std::string topic;        ///< e.g. "/tracks"
  std::string schema_name;  ///< e.g. "foxglove.SceneUpdate"
  std::string schema;       ///< JSON schema (schemaEncoding "jsonschema")
  bool latched = false;     ///< the last message goes to every new subscriber (the map)
};

/// What the server has done.
struct VizCounters {
  std::uint64_t connections = 0;   ///< WebSocket clients accepted
  std::uint64_t messages_sent = 0;
  std::uint64_t messages_dropped = 0;  ///< to clients with a full send buffer
};

class VizServer {
 public:
  /// Listens on address:port (port 0 = any free port) and serves `page_html` at "/".
  /// @throws std::runtime_error naming the address when it cannot listen (the caller turns it into its error).
  VizServer(const std::string& address, std::uint16_t port, std::vector<VizChannel> channels, std::string page_html);
  ~VizServer();
  VizServer(const VizServer&) = delete;
  VizServer& operator=(const VizServer&) = delete;

  /// The port it listens on.
  [[nodiscard]] std::uint16_t port() const noexcept;
  /// Sends `json` on channel `channel` to its subscribers (kept for new ones when latched).
  void publish(std::uint32_t channel, std::int64_t stamp_ns, std::string json);
  /// Whether a client subscribed to `channel`: callers skip building messages nobody reads
  /// (a latched channel is published regardless, for later subscribers).
  [[nodiscard]] bool subscribed(std::uint32_t channel) const;
  [[nodiscard]] VizCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cooptraj::fusion
