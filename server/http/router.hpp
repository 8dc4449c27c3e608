#pragma once
// The route table of bisnavd: {method, pattern, minimum access, handler}. Patterns are literal
// segments and "{name}" placeholders that match one non-empty segment; the parameter is given to
// the handler undecoded (handlers validate it, e.g. isSafeId). dispatch() authenticates (401),
// checks the role (403) and, for cookie sessions, the CSRF header on every method except
// GET/HEAD (403) before the handler runs. Handlers answer through Reply exactly once, from any
// thread (the session posts the answer back onto its strand).
// Thread-safety: build the table at start-up; after that the Router is read-only and shareable.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/auth.hpp"
#include "server/http/http_types.hpp"

namespace bisnav::http {

enum class Access { kPublic, kViewer, kOperator, kAdmin };
std::string_view accessName(Access a);
bool permits(Access need, Role have);

struct RequestContext {
  Request req;
  std::string path;   // target without the query
  std::string query;  // after '?', undecoded
  std::map<std::string, std::string, std::less<>> params;
  std::optional<Principal> principal;
  std::string remote;  // client address, for rate limiting and audit

  unsigned version() const { return req.version(); }
  bool keepAlive() const { return req.keep_alive(); }
  Response json(int status, const Json& body) const { return jsonResponse(version(), keepAlive(), status, body); }
  Response error(const Error& e, const Json& extra = nullptr) const {
    return errorResponse(version(), keepAlive(), e, extra);
  }
  const std::string& param(const std::string& name) const { return params.at(name); }
};

using Reply = std::function<void(Response)>;
using Handler = std::function<void(std::shared_ptr<RequestContext>, Reply)>;

struct Route {
  beast_http::verb method = beast_http::verb::get;
  std::string pattern;  // e.g. "/api/v1/maps/{id}"
  Access access = Access::kViewer;
  Handler handler;
  std::size_t body_limit = 64 * 1024;  // bytes
  std::string summary;
};

using Authenticator = std::function<std::optional<Principal>(const Request&)>;

class Router {
 public:
  void add(Route r);
  const std::vector<Route>& routes() const { return routes_; }
  void setAuthenticator(Authenticator a) { auth_ = std::move(a); }
  // Handles non-API paths (static files); called for GET/HEAD only.
  void setFallback(Handler h) { fallback_ = std::move(h); }

  struct Match {
    const Route* route = nullptr;
    bool path_known = false;  // some route has this path with another method
    std::map<std::string, std::string, std::less<>> params;
  };
  Match match(beast_http::verb method, std::string_view path) const;
  // The body limit for a request line (before the body is read): the route's, else the default.
  std::size_t bodyLimit(beast_http::verb method, std::string_view target) const;
  // Authenticates the request (Bearer token first, then the session cookie).
  std::optional<Principal> authenticate(const Request& req) const { return auth_ ? auth_(req) : std::nullopt; }

  void dispatch(std::shared_ptr<RequestContext> ctx, Reply reply) const;

  static bool isApiPath(std::string_view path);

 private:
  std::vector<Route> routes_;
  Authenticator auth_;
  Handler fallback_;
};

// Splits "a/b?c" into path and query.
void splitTarget(std::string_view target, std::string& path, std::string& query);

}  // namespace bisnav::http
