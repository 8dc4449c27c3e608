#pragma once
// The REST API v1 of docs/api.md: registers every route of the table (with its minimum access
// and body limit), the authenticator (Bearer token, then session cookie) and the static-file
// fallback into ServerContext::router. The OpenAPI document served at /api/v1/openapi.json is
// openapi.json beside this file (embedded at build time); a test checks it matches the table.
//
// Blocking work (Argon2id hashing, file writes of the user store) runs through run_blocking on a
// worker; planning runs on the backend's planner worker; handlers on the io thread stay short.
// Thread-safety: ApiServices outlives the io_context's run(); its members are internally synchronised.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "server/http/api_backend.hpp"
#include "server/http/auth.hpp"
#include "server/http/control_lease.hpp"
#include "server/http/server_context.hpp"
#include "server/http/static_files.hpp"

namespace spdlog {
class logger;
}

namespace bisnav::http {

// The one-time first-start token: valid while no user exists, consumed by /auth/setup.
class SetupToken {
 public:
  void set(std::string token);
  bool consume(std::string_view candidate);  // constant-time compare; true once
  bool active() const;

 private:
  mutable std::mutex mu_;
  std::optional<std::string> token_;
};

struct ApiServices {
  std::shared_ptr<ServerContext> server;
  AuthStore* auth = nullptr;
  SessionStore* sessions = nullptr;
  LoginRateLimiter* limiter = nullptr;
  ControlLease* lease = nullptr;
  ApiBackend* backend = nullptr;
  const StaticFiles* statics = nullptr;
  SetupToken* setup = nullptr;
  // Runs job on a worker thread (never the io thread); job must not throw.
  std::function<void(std::function<void()>)> run_blocking;
  std::shared_ptr<spdlog::logger> audit;
  std::string serial = "cycab-sim";
  std::atomic<std::uint64_t> header_id{0};

  // Audit line for every motion / configuration command.
  void logCommand(const Principal* p, std::string_view source, std::string_view command, const Status& result) const;
  // Ends a browser session: drops it and releases the lease it held.
  void endSession(const std::string& session_id) const;
};

void addApiRoutes(ApiServices& s);

// The embedded OpenAPI document (openapi.json).
const std::string& openApiDocument();

// Session cookie value from the Cookie header(s), or empty.
std::string sessionCookie(const Request& req);
inline constexpr std::string_view kSessionCookie = "bisnav_session";

}  // namespace bisnav::http
