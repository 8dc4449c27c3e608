#pragma once
// Accepts TCP connections (Beast examples' listener) and starts an HttpSession on a fresh strand
// for each, up to limits.max_connections open at once (beyond: the socket is closed at once and
// counted in connections_refused).
// Thread-safety: runs on its own strand of the io_context.
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <memory>

#include "server/http/server_context.hpp"

namespace bisnav::http {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens; port 0 picks a free port (see port()).
  static Result<std::shared_ptr<Listener>> create(boost::asio::io_context& ioc, const std::string& address,
                                                  unsigned short port, std::shared_ptr<ServerContext> ctx);
  void run();
  void stop();
  unsigned short port() const { return port_; }

 private:
  Listener(boost::asio::io_context& ioc, std::shared_ptr<ServerContext> ctx);
  void doAccept();
  void onAccept(boost::beast::error_code ec, boost::asio::ip::tcp::socket socket);

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::shared_ptr<ServerContext> ctx_;
  unsigned short port_ = 0;
};

}  // namespace bisnav::http
