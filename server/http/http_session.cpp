#include "server/http/http_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <spdlog/spdlog.h>

namespace bisnav::http {

namespace beast = boost::beast;
namespace net = boost::asio;

HttpSession::HttpSession(net::ip::tcp::socket&& socket, std::shared_ptr<ServerContext> ctx)
    : stream_(std::move(socket)), ctx_(std::move(ctx)) {
  beast::error_code ec;
  const auto ep = stream_.socket().remote_endpoint(ec);
  remote_ = ec ? std::string("?") : ep.address().to_string();
}

HttpSession::~HttpSession() {
  if (!upgraded_) ctx_->metrics.connections.fetch_sub(1, std::memory_order_relaxed);
}

void HttpSession::run() {
  net::dispatch(stream_.get_executor(), beast::bind_front_handler(&HttpSession::doRead, shared_from_this()));
}

void HttpSession::doRead() {
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(ctx_->limits.header_bytes));
  parser_->body_limit(std::max(ctx_->limits.upload_bytes, ctx_->limits.json_body_bytes));
  stream_.expires_after(ctx_->limits.idle_timeout);
  beast_http::async_read_header(stream_, buffer_, *parser_,
                                beast::bind_front_handler(&HttpSession::onHeader, shared_from_this()));
}

void HttpSession::onHeader(beast::error_code ec, std::size_t) {
  if (ec == beast_http::error::end_of_stream || ec == net::error::operation_aborted ||
      ec == beast::error::timeout || ec == net::error::connection_reset || ec == net::error::eof) {
    return doClose();
  }
  if (ec) {
    // Malformed request, header too large, or conflicting Content-Length / Transfer-Encoding.
    const bool too_big = ec == beast_http::error::header_limit;
    Response res = jsonResponse(11, false, too_big ? 431 : 400,
                                errorJson(makeError(too_big ? ErrorCode::kTooLarge : ErrorCode::kInvalidArgument,
                                                    too_big ? "request header too large" : "malformed HTTP request",
                                                    ec.message())));
    return sendAndClose(std::move(res));
  }
  const auto& req = parser_->get();
  if (req.find(beast_http::field::transfer_encoding) != req.end() &&
      req.find(beast_http::field::content_length) != req.end()) {
    return sendAndClose(jsonResponse(req.version(), false, 400,
                                     errorJson(makeError(ErrorCode::kInvalidArgument,
                                                         "both Content-Length and Transfer-Encoding given"))));
  }
  const std::size_t limit = ctx_->router.bodyLimit(req.method(), req.target());
  const auto cl = parser_->content_length();
  if (cl && *cl > limit) {
    return sendAndClose(jsonResponse(req.version(), false, 413,
                                     errorJson(makeError(ErrorCode::kTooLarge, "request body too large",
                                                         "limit " + std::to_string(limit) + " bytes"))));
  }
  parser_->body_limit(limit);
  stream_.expires_after(ctx_->limits.read_timeout);
  beast_http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
}

void HttpSession::onRead(beast::error_code ec, std::size_t) {
  if (ec == beast_http::error::body_limit) {
    return sendAndClose(jsonResponse(11, false, 413, errorJson(makeError(ErrorCode::kTooLarge, "request body too large"))));
  }
  if (ec == beast::error::timeout || ec == beast_http::error::end_of_stream || ec == net::error::operation_aborted) {
    return doClose();
  }
  if (ec) {
    return sendAndClose(jsonResponse(11, false, 400, errorJson(makeError(ErrorCode::kInvalidArgument, "malformed HTTP request",
                                                                         ec.message()))));
  }
  handle(parser_->release());
}

void HttpSession::handle(Request&& req) {
  std::string path, query;
  splitTarget(req.target(), path, query);
  if (path == ctx_->ws_path && beast::websocket::is_upgrade(req)) {
    auto principal = ctx_->router.authenticate(req);
    if (!principal) {
      return sendAndClose(errorResponse(req.version(), false, makeError(ErrorCode::kUnauthenticated, "login required")));
    }
    if (!ctx_->originAllowed(req, *principal)) {
      spdlog::warn("ws: refused upgrade from {} (Origin '{}')", remote_,
                   std::string(req[beast_http::field::origin]));
      return sendAndClose(errorResponse(req.version(), false,
                                        makeError(ErrorCode::kPermissionDenied, "Origin not allowed",
                                                  std::string(req[beast_http::field::origin]))));
    }
    if (!ctx_->on_upgrade) {
      return sendAndClose(errorResponse(req.version(), false, makeError(ErrorCode::kUnavailable, "WebSocket not available")));
    }
    upgraded_ = true;  // the WebSocket session takes over the connection count
    stream_.expires_never();
    ctx_->on_upgrade(std::move(stream_), std::move(req), std::move(*principal));
    return;
  }
  auto rc = std::make_shared<RequestContext>();
  rc->req = std::move(req);
  rc->remote = remote_;
  auto self = shared_from_this();
  Reply reply = [self](Response res) {
    auto p = std::make_shared<Response>(std::move(res));
    net::post(self->stream_.get_executor(), [self, p]() mutable { self->send(std::move(*p)); });
  };
  ctx_->router.dispatch(std::move(rc), std::move(reply));
}

void HttpSession::send(Response&& res) {
  ctx_->metrics.countStatus(res.result_int());
  res.set(beast_http::field::server, "bisnavd/" BISNAV_VERSION);
  res_ = std::make_shared<Response>(std::move(res));
  const bool close = res_->need_eof();
  stream_.expires_after(ctx_->limits.read_timeout);
  beast_http::async_write(stream_, *res_, beast::bind_front_handler(&HttpSession::onWrite, shared_from_this(), close));
}

void HttpSession::sendAndClose(Response&& res) {
  res.keep_alive(false);
  send(std::move(res));
}

void HttpSession::onWrite(bool close, beast::error_code ec, std::size_t) {
  res_.reset();
  if (ec || close) return doClose();
  doRead();
}

void HttpSession::doClose() {
  beast::error_code ec;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
}

}  // namespace bisnav::http
