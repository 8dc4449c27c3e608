#pragma once
// One WebSocket client of /api/v1/ws (protocol in docs/api.md). Receives shared, pre-serialised
// frames from the TelemetryHub into a BOUNDED queue (limits.ws_queue): when full, the oldest
// droppable frame (telemetry/scan) is discarded and counted, so a slow client never delays the
// control thread or other clients; acks, errors and events are never dropped (if the queue holds
// only those and is far over its bound, the client is disconnected as unresponsive).
// Operator commands are checked like the REST ones: role, lease for motion, workflow 409s.
// Messages ≤ limits.ws_message_bytes; ping/pong and idle timeouts from Beast's suggested settings.
// Thread-safety: everything runs on the session's strand; deliver() may be called from any thread.
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <string>

#include "server/http/api_routes.hpp"
#include "server/ws/telemetry_hub.hpp"

namespace bisnav::ws {

class WebSocketSession : public std::enable_shared_from_this<WebSocketSession> {
 public:
  WebSocketSession(boost::beast::tcp_stream&& stream, http::Principal principal, http::ApiServices& services,
                   std::shared_ptr<TelemetryHub> hub);
  ~WebSocketSession();

  void run(http::Request req);
  // Queue a message (any thread). seq is the tick number for decimation (0 = not a tick frame).
  void deliver(Topic topic, std::shared_ptr<const std::string> msg, std::uint64_t seq);

  const http::Principal& principal() const { return principal_; }
  // Topic bits (io thread: the hub reads them while fanning out).
  unsigned topics() const { return topics_; }

 private:
  void onAccept(boost::beast::error_code ec);
  void doRead();
  void onRead(boost::beast::error_code ec, std::size_t);
  void enqueue(Topic topic, std::shared_ptr<const std::string> msg, std::uint64_t seq);
  void doWrite();
  void onWrite(boost::beast::error_code ec, std::size_t);
  void handleCommand(const std::string& text);
  void sendJson(const nlohmann::json& j);
  void sendAck(const nlohmann::json& id, const nlohmann::json& result);
  void sendError(const nlohmann::json& id, const Error& e);
  void close();

  struct Out {
    std::shared_ptr<const std::string> msg;
    bool droppable = false;
  };

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  http::Principal principal_;
  http::ApiServices& services_;
  std::shared_ptr<TelemetryHub> hub_;
  std::deque<Out> queue_;
  bool writing_ = false;
  bool closed_ = false;
  unsigned topics_ = static_cast<unsigned>(Topic::kTelemetry) | static_cast<unsigned>(Topic::kEvent);
  unsigned decimation_ = 1;
  std::uint64_t drops_ = 0;
};

// The UpgradeHandler for ServerContext::on_upgrade.
http::UpgradeHandler makeUpgradeHandler(http::ApiServices& services, std::shared_ptr<TelemetryHub> hub);

}  // namespace bisnav::ws
