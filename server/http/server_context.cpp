#include "server/http/server_context.hpp"

#include <sstream>

namespace bisnav::http {

void ServerMetrics::countStatus(unsigned status) {
  if (status < 300) requests_2xx.fetch_add(1, std::memory_order_relaxed);
  else if (status < 400) requests_3xx.fetch_add(1, std::memory_order_relaxed);
  else if (status < 500) requests_4xx.fetch_add(1, std::memory_order_relaxed);
  else requests_5xx.fetch_add(1, std::memory_order_relaxed);
}

std::string ServerMetrics::text() const {
  std::ostringstream o;
  o << "# HELP bisnav_http_requests_total HTTP answers by status class.\n# TYPE bisnav_http_requests_total counter\n";
  o << "bisnav_http_requests_total{status=\"2xx\"} " << requests_2xx.load() << "\n";
  o << "bisnav_http_requests_total{status=\"3xx\"} " << requests_3xx.load() << "\n";
  o << "bisnav_http_requests_total{status=\"4xx\"} " << requests_4xx.load() << "\n";
  o << "bisnav_http_requests_total{status=\"5xx\"} " << requests_5xx.load() << "\n";
  o << "# HELP bisnav_http_connections Open HTTP/WebSocket connections.\n# TYPE bisnav_http_connections gauge\n";
  o << "bisnav_http_connections " << connections.load() << "\n";
  o << "# TYPE bisnav_http_connections_refused_total counter\nbisnav_http_connections_refused_total "
    << connections_refused.load() << "\n";
  o << "# HELP bisnav_ws_sessions Open WebSocket sessions.\n# TYPE bisnav_ws_sessions gauge\n";
  o << "bisnav_ws_sessions " << ws_sessions.load() << "\n";
  o << "# HELP bisnav_ws_dropped_total Telemetry frames dropped because a client was slow.\n"
       "# TYPE bisnav_ws_dropped_total counter\n";
  o << "bisnav_ws_dropped_total " << ws_dropped.load() << "\n";
  o << "# TYPE bisnav_ws_sent_total counter\nbisnav_ws_sent_total " << ws_sent.load() << "\n";
  o << "# HELP bisnav_commands_total Operator commands by result.\n# TYPE bisnav_commands_total counter\n";
  o << "bisnav_commands_total{result=\"ok\"} " << commands_ok.load() << "\n";
  o << "bisnav_commands_total{result=\"failed\"} " << commands_failed.load() << "\n";
  return o.str();
}

bool ServerContext::originAllowed(const Request& req, const Principal& p) const {
  const auto it = req.find(boost::beast::http::field::origin);
  if (it == req.end()) return p.kind == AuthKind::kToken;
  const std::string origin(it->value());
  for (const auto& a : allowed_origins) {
    if (a == origin) return true;
  }
  const auto host = req.find(boost::beast::http::field::host);
  if (host != req.end() && !host->value().empty()) {
    if (origin == "http://" + std::string(host->value()) || origin == "https://" + std::string(host->value())) return true;
  }
  return false;
}

}  // namespace bisnav::http
