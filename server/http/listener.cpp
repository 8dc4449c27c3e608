#include "server/http/listener.hpp"

#include <boost/asio/strand.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <spdlog/spdlog.h>

#include "server/http/http_session.hpp"

namespace bisnav::http {

namespace net = boost::asio;
namespace beast = boost::beast;

Listener::Listener(net::io_context& ioc, std::shared_ptr<ServerContext> ctx)
    : ioc_(ioc), acceptor_(net::make_strand(ioc)), ctx_(std::move(ctx)) {}

Result<std::shared_ptr<Listener>> Listener::create(net::io_context& ioc, const std::string& address, unsigned short port,
                                                   std::shared_ptr<ServerContext> ctx) {
  std::shared_ptr<Listener> l(new Listener(ioc, std::move(ctx)));
  beast::error_code ec;
  const auto addr = net::ip::make_address(address, ec);
  if (ec) return makeError(ErrorCode::kInvalidArgument, "bad listen address '" + address + "'", ec.message());
  const net::ip::tcp::endpoint ep(addr, port);
  const auto fail = [&](const char* what) {
    return makeError(ErrorCode::kIo, std::string("cannot ") + what + " " + address + ":" + std::to_string(port),
                     ec.message());
  };
  l->acceptor_.open(ep.protocol(), ec);
  if (ec) return fail("open");
  l->acceptor_.set_option(net::socket_base::reuse_address(true), ec);
  if (ec) return fail("set options on");
  l->acceptor_.bind(ep, ec);
  if (ec) return fail("bind");
  l->acceptor_.listen(net::socket_base::max_listen_connections, ec);
  if (ec) return fail("listen on");
  l->port_ = l->acceptor_.local_endpoint(ec).port();
  return l;
}

void Listener::run() {
  net::dispatch(acceptor_.get_executor(), beast::bind_front_handler(&Listener::doAccept, shared_from_this()));
}

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    beast::error_code ec;
    self->acceptor_.close(ec);
  });
}

void Listener::doAccept() {
  acceptor_.async_accept(net::make_strand(ioc_), beast::bind_front_handler(&Listener::onAccept, shared_from_this()));
}

void Listener::onAccept(beast::error_code ec, net::ip::tcp::socket socket) {
  if (ec == net::error::operation_aborted) return;  // stopped
  if (!ec) {
    if (ctx_->metrics.connections.load() >= ctx_->limits.max_connections) {
      ctx_->metrics.connections_refused.fetch_add(1, std::memory_order_relaxed);
      beast::error_code ignore;
      socket.close(ignore);
    } else {
      ctx_->metrics.connections.fetch_add(1, std::memory_order_relaxed);
      std::make_shared<HttpSession>(std::move(socket), ctx_)->run();
    }
  } else {
    spdlog::warn("http: accept failed: {}", ec.message());
  }
  if (acceptor_.is_open()) doAccept();
}

}  // namespace bisnav::http
