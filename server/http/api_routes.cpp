// Infrastructure, authentication and administration routes; navigation routes are in
// api_routes_nav.cpp.
#include "server/http/api_routes.hpp"

#include <chrono>

#include "server/http/api_routes_internal.hpp"

namespace bisnav::http {

void addNavRoutes(ApiServices& s);  // api_routes_nav.cpp

using detail::Ctx;
using detail::route;
using V = beast_http::verb;

void SetupToken::set(std::string token) {
  std::lock_guard lk(mu_);
  token_ = std::move(token);
}

bool SetupToken::consume(std::string_view candidate) {
  std::lock_guard lk(mu_);
  if (!token_ || !constantTimeEqual(*token_, candidate)) return false;
  token_.reset();
  return true;
}

bool SetupToken::active() const {
  std::lock_guard lk(mu_);
  return token_.has_value();
}

void ApiServices::logCommand(const Principal* p, std::string_view source, std::string_view command,
                             const Status& result) const {
  const std::string user = p ? p->user : std::string("-");
  if (result.ok()) {
    server->metrics.commands_ok.fetch_add(1, std::memory_order_relaxed);
    if (audit) audit->info("user={} source={} command={} result=ok", user, source, command);
  } else {
    server->metrics.commands_failed.fetch_add(1, std::memory_order_relaxed);
    if (audit) audit->info("user={} source={} command={} result={} message=\"{}\"", user, source, command,
                           errorCodeName(result.error().code), result.error().message);
  }
}

void ApiServices::endSession(const std::string& session_id) const {
  sessions->remove(session_id);
  lease->release(session_id);
}

std::string sessionCookie(const Request& req) {
  for (auto it = req.find(beast_http::field::cookie); it != req.end() && it->name() == beast_http::field::cookie; ++it) {
    std::string_view v = it->value();
    while (!v.empty()) {
      const auto semi = v.find(';');
      std::string_view part = v.substr(0, semi);
      while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
      const auto eq = part.find('=');
      if (eq != std::string_view::npos && part.substr(0, eq) == kSessionCookie) return std::string(part.substr(eq + 1));
      if (semi == std::string_view::npos) break;
      v.remove_prefix(semi + 1);
    }
  }
  return {};
}

namespace {

std::string setCookie(const std::string& id, std::chrono::seconds ttl) {
  return std::string(kSessionCookie) + "=" + id + "; Path=/; HttpOnly; SameSite=Strict; Max-Age=" +
         std::to_string(ttl.count());
}

Response withCookie(Response r, const std::string& cookie) {
  r.set(beast_http::field::set_cookie, cookie);
  return r;
}

void loginRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::post, "/api/v1/auth/login", Access::kPublic, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"username", "password"}, false);
    if (!body) return reply(c->error(body.error()));
    auto user = stringField(*body, "username", 64);
    auto pass = stringField(*body, "password", 256);
    if (!user) return reply(c->error(user.error()));
    if (!pass) return reply(c->error(pass.error()));
    const auto now = std::chrono::steady_clock::now();
    if (const int wait = s.limiter->retryAfter(c->remote, now); wait > 0) {
      Response r = c->error(makeError(ErrorCode::kRateLimited, "too many failed logins",
                                      "retry after " + std::to_string(wait) + " s"));
      r.set(beast_http::field::retry_after, std::to_string(wait));
      return reply(std::move(r));
    }
    s.run_blocking([&s, c, reply, user = *user, pass = *pass]() {
      const auto u = s.auth->findUser(user);
      // Verify against a dummy hash when the user is unknown, so timing does not reveal names.
      static const std::string kDummy = hashPassword("not-a-real-password").value();
      const bool ok = verifyPassword(u ? u->hash : kDummy, pass) && u.has_value();
      if (!ok) {
        s.limiter->fail(c->remote, std::chrono::steady_clock::now());
        spdlog::warn("auth: failed login for '{}' from {}", user, c->remote);
        return reply(c->error(makeError(ErrorCode::kUnauthenticated, "wrong username or password")));
      }
      s.limiter->succeed(c->remote);
      const Principal p = s.sessions->create(u->username, u->role);
      spdlog::info("auth: {} ({}) logged in from {}", p.user, roleName(p.role), c->remote);
      reply(withCookie(c->json(200, meJson(p)), setCookie(p.session_id, s.sessions->ttl())));
    });
  }, "Log in with username and password; sets the session cookie"));

  router.add(route(V::post, "/api/v1/auth/setup", Access::kPublic, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"setupToken", "username", "password"}, false);
    if (!body) return reply(c->error(body.error()));
    auto token = stringField(*body, "setupToken", 128);
    auto user = stringField(*body, "username", 64);
    auto pass = stringField(*body, "password", 256);
    if (!token) return reply(c->error(token.error()));
    if (!user) return reply(c->error(user.error()));
    if (!pass) return reply(c->error(pass.error()));
    if (!isSafeId(*user)) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad username", "[A-Za-z0-9_-]{1,64}")));
    if (auto st = checkPasswordPolicy(*pass); !st) return reply(c->error(st.error()));
    if (!s.auth->empty() || !s.setup->consume(*token)) {
      s.limiter->fail(c->remote, std::chrono::steady_clock::now());
      return reply(c->error(makeError(ErrorCode::kPermissionDenied, "setup token invalid or already used")));
    }
    s.run_blocking([&s, c, reply, user = *user, pass = *pass]() {
      auto h = hashPassword(pass);
      if (!h) return reply(c->error(h.error()));
      if (auto st = s.auth->putUser({user, Role::kAdmin, *h}); !st) return reply(c->error(st.error()));
      const Principal p = s.sessions->create(user, Role::kAdmin);
      s.logCommand(&p, "rest", "setup", okStatus());
      reply(withCookie(c->json(201, meJson(p)), setCookie(p.session_id, s.sessions->ttl())));
    });
  }, "Create the first admin with the one-time setup token"));

  router.add(route(V::post, "/api/v1/auth/logout", Access::kViewer, [&s](Ctx c, Reply reply) {
    if (c->principal->kind == AuthKind::kCookie) s.endSession(c->principal->session_id);
    Response r = c->json(200, Json{{"ok", true}});
    r.set(beast_http::field::set_cookie,
          std::string(kSessionCookie) + "=; Path=/; HttpOnly; SameSite=Strict; Max-Age=0");
    reply(std::move(r));
  }, "End the session (and release its lease)"));

  router.add(route(V::get, "/api/v1/auth/me", Access::kViewer,
                   [](Ctx c, Reply reply) { reply(c->json(200, meJson(*c->principal))); }, "Who am I"));
}

void adminRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::get, "/api/v1/users", Access::kAdmin, [&s](Ctx c, Reply reply) {
    Json users = Json::array();
    for (const auto& u : s.auth->users()) users.push_back({{"username", u.username}, {"role", roleName(u.role)}});
    reply(c->json(200, Json{{"users", users}}));
  }, "List users"));

  router.add(route(V::post, "/api/v1/users", Access::kAdmin, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"username", "password", "role"}, false);
    if (!body) return reply(c->error(body.error()));
    auto user = stringField(*body, "username", 64);
    auto pass = stringField(*body, "password", 256);
    auto role_s = stringField(*body, "role", 16);
    if (!user) return reply(c->error(user.error()));
    if (!pass) return reply(c->error(pass.error()));
    if (!role_s) return reply(c->error(role_s.error()));
    const auto role = roleFromName(*role_s);
    if (!role) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad role '" + *role_s + "'", "viewer|operator|admin")));
    if (!isSafeId(*user)) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad username", "[A-Za-z0-9_-]{1,64}")));
    if (auto st = checkPasswordPolicy(*pass); !st) return reply(c->error(st.error()));
    s.run_blocking([&s, c, reply, user = *user, pass = *pass, role = *role]() {
      auto h = hashPassword(pass);
      Status st = h ? s.auth->putUser({user, role, *h}) : Status(h.error());
      if (st) {
        for (const auto& id : s.sessions->removeUser(user)) s.lease->release(id);  // role may have changed
      }
      s.logCommand(&*c->principal, "rest", "user.put " + user, st);
      if (!st) return reply(c->error(st.error()));
      reply(c->json(201, Json{{"username", user}, {"role", roleName(role)}}));
    });
  }, "Create or replace a user"));

  router.add(route(V::delete_, "/api/v1/users/{name}", Access::kAdmin, [&s](Ctx c, Reply reply) {
    const std::string name = c->param("name");
    if (!isSafeId(name)) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad user name")));
    if (name == c->principal->user) return reply(c->error(makeError(ErrorCode::kConflict, "cannot delete yourself")));
    const Status st = s.auth->removeUser(name);
    if (st) {
      for (const auto& id : s.sessions->removeUser(name)) s.lease->release(id);
    }
    s.logCommand(&*c->principal, "rest", "user.delete " + name, st);
    if (!st) return reply(c->error(st.error()));
    reply(c->json(200, Json{{"ok", true}}));
  }, "Delete a user (ends their sessions)"));

  router.add(route(V::get, "/api/v1/tokens", Access::kAdmin, [&s](Ctx c, Reply reply) {
    Json tokens = Json::array();
    for (const auto& t : s.auth->tokens()) {
      tokens.push_back({{"name", t.name}, {"role", roleName(t.role)}, {"created", t.created}});
    }
    reply(c->json(200, Json{{"tokens", tokens}}));
  }, "List API tokens"));

  router.add(route(V::post, "/api/v1/tokens", Access::kAdmin, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"name", "role"}, false);
    if (!body) return reply(c->error(body.error()));
    auto name = stringField(*body, "name", 64);
    auto role_s = stringField(*body, "role", 16);
    if (!name) return reply(c->error(name.error()));
    if (!role_s) return reply(c->error(role_s.error()));
    const auto role = roleFromName(*role_s);
    if (!role) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad role '" + *role_s + "'", "viewer|operator|admin")));
    if (!isSafeId(*name)) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad token name", "[A-Za-z0-9_-]{1,64}")));
    s.run_blocking([&s, c, reply, name = *name, role = *role]() {
      auto t = s.auth->createToken(name, role);
      s.logCommand(&*c->principal, "rest", "token.create " + name, t ? okStatus() : Status(t.error()));
      if (!t) return reply(c->error(t.error()));
      reply(c->json(201, Json{{"name", name}, {"role", roleName(role)}, {"token", *t}}));
    });
  }, "Create an API token (shown once)"));

  router.add(route(V::delete_, "/api/v1/tokens/{name}", Access::kAdmin, [&s](Ctx c, Reply reply) {
    const std::string name = c->param("name");
    if (!isSafeId(name)) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad token name")));
    const Status st = s.auth->removeToken(name);
    if (st) s.lease->release("token:" + name);
    s.logCommand(&*c->principal, "rest", "token.delete " + name, st);
    if (!st) return reply(c->error(st.error()));
    reply(c->json(200, Json{{"ok", true}}));
  }, "Revoke an API token"));
}

void infraRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::get, "/api/v1/health", Access::kPublic, [&s](Ctx c, Reply reply) {
    const auto frame = s.backend->telemetry();
    reply(c->json(200, Json{{"status", frame ? "ok" : "starting"},
                            {"version", BISNAV_VERSION},
                            {"uptime", s.backend->uptime()},
                            {"backend", s.backend->backendName()},
                            {"setupRequired", s.auth->empty()}}));
  }, "Liveness and version"));

  router.add(route(V::get, "/api/v1/openapi.json", Access::kPublic, [](Ctx c, Reply reply) {
    Response r{beast_http::status::ok, c->version()};
    r.set(beast_http::field::content_type, "application/json");
    r.set(beast_http::field::cache_control, "no-cache");
    r.keep_alive(c->keepAlive());
    r.body() = openApiDocument();
    r.prepare_payload();
    reply(std::move(r));
  }, "This API as OpenAPI 3"));

  router.add(route(V::get, "/metrics", Access::kPublic, [&s](Ctx c, Reply reply) {
    Response r{beast_http::status::ok, c->version()};
    r.set(beast_http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    r.set(beast_http::field::cache_control, "no-store");
    r.keep_alive(c->keepAlive());
    r.body() = s.server->metrics.text() + s.backend->metricsText();
    r.prepare_payload();
    reply(std::move(r));
  }, "Prometheus metrics"));

  router.add(route(V::get, "/api/v1/ws", Access::kViewer, [](Ctx c, Reply reply) {
    Response r = c->error(makeError(ErrorCode::kInvalidArgument, "WebSocket upgrade required",
                                    "connect with a WebSocket client (Upgrade: websocket)"));
    r.result(beast_http::status::upgrade_required);
    r.set(beast_http::field::upgrade, "websocket");
    reply(std::move(r));
  }, "WebSocket: telemetry and operator commands"));
}

}  // namespace

void addApiRoutes(ApiServices& s) {
  ApiServices* sp = &s;
  s.server->router.setAuthenticator([sp](const Request& req) -> std::optional<Principal> {
    const auto auth = req.find(beast_http::field::authorization);
    if (auth != req.end()) {
      std::string_view v = auth->value();
      if (v.size() > 7 && (v.substr(0, 7) == "Bearer " || v.substr(0, 7) == "bearer ")) {
        return sp->auth->verifyToken(v.substr(7));
      }
      return std::nullopt;
    }
    const std::string id = sessionCookie(req);
    if (id.empty()) return std::nullopt;
    return sp->sessions->find(id);
  });
  s.server->router.setFallback([sp](Ctx c, Reply reply) { reply(sp->statics->respond(c->req, c->path)); });
  infraRoutes(s);
  loginRoutes(s);
  adminRoutes(s);
  addNavRoutes(s);
}

}  // namespace bisnav::http
