#pragma once
// One HTTP/1.1 connection (Beast 1.74, after the advanced_server / chat-multi examples): reads a
// request header (≤ limits.header_bytes), rejects ambiguous framing (Content-Length together with
// Transfer-Encoding -> 400 + close, Beast's parser flags it), applies the route's body limit
// (413 + close), hands WebSocket upgrades of the ws path to ServerContext::on_upgrade after
// authentication and the Origin check, and otherwise dispatches through the Router. One request
// is handled at a time (no pipelining queue): the next read starts after the answer is written.
// Timeouts: idle_timeout while waiting for a request, read_timeout for the rest of it.
// Thread-safety: all members are touched on the session's strand only; Reply posts back onto it.
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <memory>
#include <optional>
#include <string>

#include "server/http/server_context.hpp"

namespace bisnav::http {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<ServerContext> ctx);
  ~HttpSession();
  HttpSession(const HttpSession&) = delete;
  HttpSession& operator=(const HttpSession&) = delete;

  void run();

 private:
  void doRead();
  void onHeader(boost::beast::error_code ec, std::size_t);
  void onRead(boost::beast::error_code ec, std::size_t);
  void handle(Request&& req);
  void send(Response&& res);
  void sendAndClose(Response&& res);
  void onWrite(bool close, boost::beast::error_code ec, std::size_t);
  void doClose();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::shared_ptr<ServerContext> ctx_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::shared_ptr<Response> res_;
  std::string remote_;
  bool upgraded_ = false;
};

}  // namespace bisnav::http
