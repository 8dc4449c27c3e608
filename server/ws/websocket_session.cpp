#include "server/ws/websocket_session.hpp"

#include <boost/asio/post.hpp>
#include <spdlog/spdlog.h>

#include "server/http/status_json.hpp"

namespace bisnav::ws {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using http::Json;

WebSocketSession::WebSocketSession(beast::tcp_stream&& stream, http::Principal principal, http::ApiServices& services,
                                   std::shared_ptr<TelemetryHub> hub)
    : ws_(std::move(stream)), principal_(std::move(principal)), services_(services), hub_(std::move(hub)) {}

WebSocketSession::~WebSocketSession() {
  services_.server->metrics.connections.fetch_sub(1, std::memory_order_relaxed);
  // A token client's lease ends with its connection; a browser's ends with its login session.
  if (principal_.kind == http::AuthKind::kToken) services_.lease->release(principal_.session_id);
}

void WebSocketSession::run(http::Request req) {
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "bisnavd/" BISNAV_VERSION); }));
  ws_.read_message_max(services_.server->limits.ws_message_bytes);
  auto r = std::make_shared<http::Request>(std::move(req));
  ws_.async_accept(*r, [self = shared_from_this(), r](beast::error_code ec) { self->onAccept(ec); });
}

void WebSocketSession::onAccept(beast::error_code ec) {
  if (ec) {
    spdlog::debug("ws: accept failed: {}", ec.message());
    return;
  }
  hub_->join(shared_from_this());
  spdlog::info("ws: {} ({}) connected", principal_.user, http::roleName(principal_.role));
  sendJson(Json{{"type", "hello"},
                {"protocol", 1},
                {"username", principal_.user},
                {"role", std::string(http::roleName(principal_.role))},
                {"session", principal_.session_id.substr(0, 8)},
                {"lease", http::leaseJson(services_.lease->holder(), &principal_)},
                {"mission", http::missionJson(services_.backend->mission())}});
  doRead();
}

void WebSocketSession::doRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&WebSocketSession::onRead, shared_from_this()));
}

void WebSocketSession::onRead(beast::error_code ec, std::size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      spdlog::warn("ws: {} sent a message over {} bytes; closing", principal_.user, services_.server->limits.ws_message_bytes);
    }
    return close();
  }
  std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  if (!ws_.got_text()) {
    sendError(nullptr, makeError(ErrorCode::kInvalidArgument, "binary messages are not accepted"));
  } else {
    handleCommand(text);
  }
  doRead();
}

void WebSocketSession::close() {
  if (closed_) return;
  closed_ = true;
  hub_->leave(this);
  spdlog::info("ws: {} disconnected ({} telemetry frames dropped)", principal_.user, drops_);
}

void WebSocketSession::deliver(Topic topic, std::shared_ptr<const std::string> msg, std::uint64_t seq) {
  net::post(ws_.get_executor(), [self = shared_from_this(), topic, msg = std::move(msg), seq]() mutable {
    self->enqueue(topic, std::move(msg), seq);
  });
}

void WebSocketSession::enqueue(Topic topic, std::shared_ptr<const std::string> msg, std::uint64_t seq) {
  if (closed_) return;
  if (!(topics_ & static_cast<unsigned>(topic))) return;
  const bool droppable = topic != Topic::kEvent;
  if (topic == Topic::kTelemetry && decimation_ > 1 && seq % decimation_ != 0) return;
  const std::size_t limit = services_.server->limits.ws_queue;
  if (queue_.size() >= limit) {
    // Drop the oldest droppable frame that is not being written (index 0 is in flight).
    bool dropped = false;
    for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) {
      if (queue_[i].droppable) {
        queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
        dropped = true;
        break;
      }
    }
    if (!dropped && droppable) {
      ++drops_;
      services_.server->metrics.ws_dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    if (dropped) {
      ++drops_;
      services_.server->metrics.ws_dropped.fetch_add(1, std::memory_order_relaxed);
    }
    if (!dropped && queue_.size() >= 4 * limit) {
      spdlog::warn("ws: {} does not read its events; closing", principal_.user);
      beast::get_lowest_layer(ws_).close();
      return close();
    }
  }
  queue_.push_back({std::move(msg), droppable});
  if (!writing_) doWrite();
}

void WebSocketSession::doWrite() {
  writing_ = true;
  ws_.text(true);
  ws_.async_write(net::buffer(*queue_.front().msg),
                  beast::bind_front_handler(&WebSocketSession::onWrite, shared_from_this()));
}

void WebSocketSession::onWrite(beast::error_code ec, std::size_t) {
  writing_ = false;
  if (ec) {
    queue_.clear();
    return close();
  }
  services_.server->metrics.ws_sent.fetch_add(1, std::memory_order_relaxed);
  queue_.pop_front();
  if (!queue_.empty() && !closed_) doWrite();
}

void WebSocketSession::sendJson(const Json& j) {
  enqueue(Topic::kEvent, std::make_shared<const std::string>(j.dump(-1, ' ', false, Json::error_handler_t::replace)), 0);
}

void WebSocketSession::sendAck(const Json& id, const Json& result) {
  sendJson(Json{{"type", "ack"}, {"id", id}, {"result", result}});
}

void WebSocketSession::sendError(const Json& id, const Error& e) {
  Json err = http::errorJson(e);
  if (e.code == ErrorCode::kConflict) err["state"] = std::string(mission::stateName(services_.backend->mission().snapshot.state));
  sendJson(Json{{"type", "error"}, {"id", id}, {"error", err}});
}

http::UpgradeHandler makeUpgradeHandler(http::ApiServices& services, std::shared_ptr<TelemetryHub> hub) {
  return [&services, hub](beast::tcp_stream&& stream, http::Request&& req, http::Principal principal) {
    std::make_shared<WebSocketSession>(std::move(stream), std::move(principal), services, hub)->run(std::move(req));
  };
}

}  // namespace bisnav::ws
