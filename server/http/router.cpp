#include "server/http/router.hpp"

#include <exception>

namespace bisnav::http {
namespace {

std::vector<std::string_view> segments(std::string_view p) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i <= p.size()) {
    std::size_t j = p.find('/', i);
    if (j == std::string_view::npos) j = p.size();
    if (j > i) out.push_back(p.substr(i, j - i));
    else if (i != 0 && j == i && j != p.size()) out.push_back({});  // empty inner segment "a//b"
    i = j + 1;
  }
  return out;
}

bool matchPattern(std::string_view pattern, std::string_view path,
                  std::map<std::string, std::string, std::less<>>& params) {
  const auto ps = segments(pattern);
  const auto xs = segments(path);
  if (ps.size() != xs.size()) return false;
  if (!path.empty() && path.back() == '/' && path.size() > 1) return false;
  std::map<std::string, std::string, std::less<>> out;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto p = ps[i];
    if (p.size() > 2 && p.front() == '{' && p.back() == '}') {
      if (xs[i].empty()) return false;
      out[std::string(p.substr(1, p.size() - 2))] = std::string(xs[i]);
    } else if (p != xs[i]) {
      return false;
    }
  }
  params = std::move(out);
  return true;
}

}  // namespace

std::string_view accessName(Access a) {
  switch (a) {
    case Access::kPublic: return "public";
    case Access::kViewer: return "viewer";
    case Access::kOperator: return "operator";
    case Access::kAdmin: return "admin";
  }
  return "public";
}

bool permits(Access need, Role have) {
  switch (need) {
    case Access::kPublic: return true;
    case Access::kViewer: return true;
    case Access::kOperator: return have == Role::kOperator || have == Role::kAdmin;
    case Access::kAdmin: return have == Role::kAdmin;
  }
  return false;
}

void splitTarget(std::string_view target, std::string& path, std::string& query) {
  const auto q = target.find('?');
  path = std::string(target.substr(0, q));
  query = q == std::string_view::npos ? std::string() : std::string(target.substr(q + 1));
}

bool Router::isApiPath(std::string_view path) {
  return path == "/api" || path.rfind("/api/", 0) == 0 || path == "/metrics";
}

void Router::add(Route r) { routes_.push_back(std::move(r)); }

Router::Match Router::match(beast_http::verb method, std::string_view path) const {
  Match m;
  for (const auto& r : routes_) {
    std::map<std::string, std::string, std::less<>> params;
    if (!matchPattern(r.pattern, path, params)) continue;
    const bool method_ok = r.method == method || (method == beast_http::verb::head && r.method == beast_http::verb::get);
    if (method_ok) {
      m.route = &r;
      m.params = std::move(params);
      return m;
    }
    m.path_known = true;
  }
  return m;
}

std::size_t Router::bodyLimit(beast_http::verb method, std::string_view target) const {
  std::string path, query;
  splitTarget(target, path, query);
  const Match m = match(method, path);
  return m.route ? m.route->body_limit : 64 * 1024;
}

void Router::dispatch(std::shared_ptr<RequestContext> ctx, Reply reply) const {
  splitTarget(ctx->req.target(), ctx->path, ctx->query);
  if (!isApiPath(ctx->path)) {
    if ((ctx->req.method() == beast_http::verb::get || ctx->req.method() == beast_http::verb::head) && fallback_) {
      fallback_(std::move(ctx), std::move(reply));
      return;
    }
    reply(ctx->error(makeError(ErrorCode::kNotFound, "no such resource", std::string(ctx->path))));
    return;
  }
  Match m = match(ctx->req.method(), ctx->path);
  if (!m.route) {
    if (m.path_known) {
      Response r = ctx->json(405, errorJson(makeError(ErrorCode::kInvalidArgument, "method not allowed on " + ctx->path,
                                                      std::string(ctx->req.method_string()))));
      reply(std::move(r));
    } else {
      reply(ctx->error(makeError(ErrorCode::kNotFound, "no route " + ctx->path)));
    }
    return;
  }
  ctx->params = std::move(m.params);
  ctx->principal = authenticate(ctx->req);
  const Route& route = *m.route;
  if (route.access != Access::kPublic) {
    if (!ctx->principal) {
      reply(ctx->error(makeError(ErrorCode::kUnauthenticated, "login required",
                                 "send the session cookie or Authorization: Bearer <token>")));
      return;
    }
    if (!permits(route.access, ctx->principal->role)) {
      reply(ctx->error(makeError(ErrorCode::kPermissionDenied,
                                 "role " + std::string(roleName(ctx->principal->role)) + " may not " +
                                     std::string(ctx->req.method_string()) + " " + route.pattern,
                                 "needs " + std::string(accessName(route.access)))));
      return;
    }
  }
  const auto method = ctx->req.method();
  if (route.access != Access::kPublic && ctx->principal && ctx->principal->kind == AuthKind::kCookie &&
      method != beast_http::verb::get &&
      method != beast_http::verb::head) {
    const auto it = ctx->req.find("X-CSRF-Token");
    if (it == ctx->req.end() || !constantTimeEqual(it->value(), ctx->principal->csrf)) {
      reply(ctx->error(makeError(ErrorCode::kPermissionDenied, "missing or wrong X-CSRF-Token header",
                                 "cookie-authenticated requests other than GET need the csrfToken of the session")));
      return;
    }
  }
  try {
    route.handler(ctx, reply);
  } catch (const std::exception& e) {
    reply(ctx->error(makeError(ErrorCode::kInternal, "handler failed", e.what())));
  }
}

}  // namespace bisnav::http
