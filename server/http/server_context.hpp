#pragma once
// Everything the listener and its sessions share: limits, the router, auth stores, the lease,
// the Origin allowlist, counters for /metrics, and the WebSocket upgrade hook (set by the
// composition root to bisnav_ws, which keeps bisnav_http free of a dependency on it).
// Thread-safety: configure before listening; afterwards members are read-only or internally
// synchronised (atomics, the stores' own mutexes).
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/http/auth.hpp"
#include "server/http/control_lease.hpp"
#include "server/http/router.hpp"

namespace bisnav::http {

struct HttpLimits {
  std::size_t header_bytes = 8 * 1024;
  std::size_t json_body_bytes = 64 * 1024;
  std::size_t upload_bytes = 32u << 20;
  std::size_t ws_message_bytes = 64 * 1024;
  std::size_t ws_queue = 16;  // messages per WebSocket session
  std::chrono::seconds read_timeout{10};
  std::chrono::seconds idle_timeout{30};
  int max_connections = 64;
};

struct ServerMetrics {
  std::atomic<std::uint64_t> requests_2xx{0}, requests_3xx{0}, requests_4xx{0}, requests_5xx{0};
  std::atomic<int> connections{0};
  std::atomic<std::uint64_t> connections_refused{0};
  std::atomic<int> ws_sessions{0};
  std::atomic<std::uint64_t> ws_dropped{0};
  std::atomic<std::uint64_t> ws_sent{0};
  std::atomic<std::uint64_t> commands_ok{0}, commands_failed{0};
  void countStatus(unsigned status);
  std::string text() const;  // Prometheus lines
};

using UpgradeHandler =
    std::function<void(boost::beast::tcp_stream&& stream, Request&& req, Principal principal)>;

struct ServerContext {
  HttpLimits limits;
  Router router;
  ServerMetrics metrics;
  std::vector<std::string> allowed_origins;  // exact "scheme://host[:port]"
  UpgradeHandler on_upgrade;
  std::string ws_path = "/api/v1/ws";
  std::function<double()> now;  // s, uptime clock for leases

  // Origin check for WebSocket upgrades: allowlist or "http://<Host>"; a missing Origin is only
  // accepted for bearer-token clients (not browsers).
  bool originAllowed(const Request& req, const Principal& p) const;
};

}  // namespace bisnav::http
