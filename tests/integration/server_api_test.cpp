// bisnavd end-to-end over loopback: route x role matrix from the served OpenAPI document (which a
// unit test ties to the router), limits, framing, traversal, CSRF, lease, 409s, WebSocket Origin
// check, telemetry and the teleop dead-man.
#include "tests/integration/server_harness.hpp"

namespace bisnav::test {
namespace {

class ServerApi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new Server();
    server_->start();
    // Admin logs in with the cookie and makes role tokens.
    auto login = server_->request(bhttp::verb::post, "/api/v1/auth/login", R"({"username":"admin","password":"adminpass123"})");
    ASSERT_EQ(login.status, 200) << login.body;
    cookie_ = login.headers["Set-Cookie"].substr(0, login.headers["Set-Cookie"].find(';'));
    csrf_ = login.json()["csrfToken"].get<std::string>();
    for (const char* role : {"viewer", "operator", "admin"}) {
      for (int k = 0; k < 2; ++k) {
        const std::string name = std::string(role) + std::to_string(k);
        auto r = server_->request(bhttp::verb::post, "/api/v1/tokens", Json{{"name", name}, {"role", role}}.dump(),
                                  {{"Cookie", cookie_}, {"X-CSRF-Token", csrf_}});
        ASSERT_EQ(r.status, 201) << r.body;
        tokens_[name] = r.json()["token"].get<std::string>();
      }
    }
  }
  static void TearDownTestSuite() {
    server_->stop();
    delete server_;
  }
  static std::map<std::string, std::string> bearer(const std::string& name) {
    return {{"Authorization", "Bearer " + tokens_.at(name)}};
  }
  static HttpResult as(const std::string& token, bhttp::verb m, const std::string& target, const std::string& body = {}) {
    return server_->request(m, target, body, bearer(token));
  }

  static Server* server_;
  static std::string cookie_, csrf_;
  static std::map<std::string, std::string> tokens_;
};
Server* ServerApi::server_ = nullptr;
std::string ServerApi::cookie_, ServerApi::csrf_;
std::map<std::string, std::string> ServerApi::tokens_;

std::string fill(std::string path) {
  for (auto p = path.find('{'); p != std::string::npos; p = path.find('{')) path.replace(p, path.find('}') - p + 1, "nosuch");
  return path;
}

TEST_F(ServerApi, EveryRouteTimesRole) {
  auto doc = server_->request(bhttp::verb::get, "/api/v1/openapi.json").json();
  ASSERT_TRUE(doc.contains("paths"));
  const std::vector<std::pair<std::string, int>> roles{{"viewer0", 0}, {"operator0", 1}, {"admin0", 2}};
  int checked = 0;
  for (auto& [path, ops] : doc["paths"].items()) {
    for (auto& [method, op] : ops.items()) {
      const auto verb = bhttp::string_to_verb(std::string(method == "delete" ? "DELETE" : method == "put" ? "PUT"
                                                          : method == "post" ? "POST" : "GET"));
      const std::string access = op["x-bisnav-access"].get<std::string>();
      const std::string target = fill(path);
      if (path == "/api/v1/auth/logout") continue;  // would end the token's nothing; checked below
      const auto anon = server_->request(verb, target, "{}");
      if (access == "public") {
        EXPECT_NE(anon.status, 401) << method << " " << path;
        continue;
      }
      EXPECT_EQ(anon.status, 401) << method << " " << path << ": " << anon.body;
      const int need = access == "viewer" ? 0 : access == "operator" ? 1 : 2;
      for (const auto& [tok, level] : roles) {
        const auto r = as(tok, verb, target, "{}");
        if (level < need) {
          EXPECT_EQ(r.status, 403) << method << " " << path << " as " << tok << ": " << r.body;
        } else {
          EXPECT_NE(r.status, 401) << method << " " << path << " as " << tok;
          EXPECT_NE(r.status, 403) << method << " " << path << " as " << tok << ": " << r.body;
          EXPECT_NE(r.status, 404 * (r.json().value("message", "").rfind("no route", 0) == 0)) << path;
        }
        // Free the lease again so that other routes are not 409 for the next token.
        (void)as(tok, bhttp::verb::delete_, "/api/v1/lease");
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 25);
}

TEST_F(ServerApi, MapGridUnknownIdIs404WithError) {
  const auto r = as("viewer0", bhttp::verb::get, "/api/v1/maps/nosuch/grid");
  EXPECT_EQ(r.status, 404) << r.body;
  EXPECT_EQ(r.json().value("code", ""), "NOT_FOUND") << r.body;
  EXPECT_NE(r.json().value("message", "").find("nosuch"), std::string::npos) << r.body;
  EXPECT_TRUE(r.json().contains("details")) << r.body;
  const auto bad = as("viewer0", bhttp::verb::get, "/api/v1/maps/bad%20id/grid");
  EXPECT_EQ(bad.status, 400) << bad.body;
}

TEST_F(ServerApi, CookiePostNeedsCsrf) {
  auto no = server_->request(bhttp::verb::post, "/api/v1/lease", "{}", {{"Cookie", cookie_}});
  EXPECT_EQ(no.status, 403);
  EXPECT_NE(no.body.find("CSRF"), std::string::npos);
  auto yes = server_->request(bhttp::verb::post, "/api/v1/lease", "{}", {{"Cookie", cookie_}, {"X-CSRF-Token", csrf_}});
  EXPECT_EQ(yes.status, 200) << yes.body;
  (void)server_->request(bhttp::verb::delete_, "/api/v1/lease", "", {{"Cookie", cookie_}, {"X-CSRF-Token", csrf_}});
}

TEST_F(ServerApi, BadJsonUnknownFieldsAndOversize) {
  auto bad = as("operator0", bhttp::verb::post, "/api/v1/missions", "{\"goal\": ");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["code"], "PARSE_ERROR");
  auto unknown = as("operator0", bhttp::verb::post, "/api/v1/missions", R"({"goal":{"x":1,"y":2},"speed":3})");
  EXPECT_EQ(unknown.status, 400);
  EXPECT_NE(unknown.json()["message"].get<std::string>().find("speed"), std::string::npos);
  const std::string big = "{\"goal\":{\"x\":1,\"y\":2},\"pad\":\"" + std::string(70 * 1024, 'a') + "\"}";
  auto huge = as("operator0", bhttp::verb::post, "/api/v1/missions", big);
  EXPECT_EQ(huge.status, 413);
  const std::string hdr = "GET /api/v1/health HTTP/1.1\r\nHost: x\r\nX-Pad: " + std::string(9000, 'b') + "\r\n\r\n";
  EXPECT_EQ(server_->raw(hdr).status, 431);
}

TEST_F(ServerApi, AmbiguousFramingRejected) {
  const std::string req =
      "POST /api/v1/auth/login HTTP/1.1\r\nHost: x\r\nContent-Length: 4\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n";
  EXPECT_EQ(server_->raw(req).status, 400);
}

TEST_F(ServerApi, PathTraversalNeverReachesFiles) {
  for (const char* t : {"/../../../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/assets/../../../etc/passwd",
                        "/..%2f..%2fetc%2fpasswd", "/api/v1/maps/..%2f..%2fetc%2fpasswd"}) {
    auto r = server_->request(bhttp::verb::get, t, "", bearer("viewer0"));
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << t;
    EXPECT_NE(r.status, 200) << t;
  }
  auto m = as("viewer0", bhttp::verb::get, "/api/v1/maps/..");
  EXPECT_EQ(m.status, 400);
  auto ui = server_->request(bhttp::verb::get, "/");
  EXPECT_EQ(ui.status, 200);
  EXPECT_NE(ui.body.find("not built"), std::string::npos);  // placeholder page without web/dist
}

TEST_F(ServerApi, WorkflowConflictsAreReportedWithState) {
  // The route matrix may have left a mapping drive running (same server when run in one process).
  if (as("viewer0", bhttp::verb::get, "/api/v1/state").json()["mission"]["state"] == "mapping") {
    ASSERT_EQ(as("operator0", bhttp::verb::post, "/api/v1/mapping/stop", R"({"save":false})").status, 200);
  }
  auto r = as("operator0", bhttp::verb::post, "/api/v1/missions/current/accept");
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(r.json()["state"], "idle");
  auto s = as("operator0", bhttp::verb::post, "/api/v1/missions/current/start");
  EXPECT_EQ(s.status, 409);
  (void)as("operator0", bhttp::verb::delete_, "/api/v1/lease");
  auto plan = as("operator0", bhttp::verb::post, "/api/v1/missions", R"({"goal":{"x":20,"y":9.5,"theta":0}})");
  EXPECT_EQ(plan.status, 409) << plan.body;  // no map yet
  auto st = as("viewer0", bhttp::verb::get, "/api/v1/state").json();
  EXPECT_EQ(st["mission"]["state"], "idle");
}

TEST_F(ServerApi, LeaseOneDriverAtATime) {
  auto a = as("operator0", bhttp::verb::post, "/api/v1/lease", "{}");
  ASSERT_EQ(a.status, 200) << a.body;
  EXPECT_TRUE(a.json()["mine"].get<bool>());
  auto b = as("operator1", bhttp::verb::post, "/api/v1/mapping/start", "{}");
  EXPECT_EQ(b.status, 409);
  EXPECT_NE(b.body.find("lease"), std::string::npos);
  auto stop = as("viewer0", bhttp::verb::post, "/api/v1/instantActions", R"({"actions":[{"actionType":"stop"}]})");
  EXPECT_EQ(stop.status, 200) << stop.body;  // STOP from anyone authenticated
  auto force = as("operator1", bhttp::verb::post, "/api/v1/lease", R"({"force":true})");
  EXPECT_EQ(force.status, 403);
  EXPECT_EQ(as("operator0", bhttp::verb::delete_, "/api/v1/lease").status, 200);
  EXPECT_EQ(as("operator1", bhttp::verb::post, "/api/v1/lease", "{}").status, 200);
  EXPECT_EQ(as("operator1", bhttp::verb::delete_, "/api/v1/lease").status, 200);
}

struct WsClient {
  net::io_context ioc;
  beast::websocket::stream<beast::tcp_stream> ws{ioc};
  beast::error_code connect(unsigned short port, const std::map<std::string, std::string>& headers) {
    beast::error_code ec;
    beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port), ec);
    if (ec) return ec;
    ws.set_option(beast::websocket::stream_base::decorator([headers](beast::websocket::request_type& req) {
      for (const auto& [k, v] : headers) req.set(k, v);
    }));
    ws.handshake("127.0.0.1:" + std::to_string(port), "/api/v1/ws", ec);
    return ec;
  }
  Json read() {
    beast::flat_buffer b;
    beast::get_lowest_layer(ws).expires_after(std::chrono::seconds(3));
    ws.read(b);
    return Json::parse(beast::buffers_to_string(b.data()));
  }
  Json readType(const std::string& type) {
    for (int i = 0; i < 200; ++i) {
      Json j = read();
      if (j["type"] == type) return j;
    }
    return {};
  }
  void send(const Json& j) { ws.write(net::buffer(j.dump())); }
};

TEST_F(ServerApi, WebSocketForgedOriginRefused) {
  WsClient c;
  auto h = bearer("viewer0");
  h["Origin"] = "http://evil.example";
  EXPECT_TRUE(c.connect(server_->port(), h)) << "a forged Origin must not upgrade";
  WsClient cookie_no_origin;
  EXPECT_TRUE(cookie_no_origin.connect(server_->port(), {{"Cookie", cookie_}})) << "browser cookie without Origin";
  WsClient ok;
  EXPECT_FALSE(ok.connect(server_->port(), {{"Cookie", cookie_}, {"Origin", "http://localhost:8080"}}));
}

TEST_F(ServerApi, TelemetryAndTeleopDeadMan) {
  WsClient c;
  ASSERT_FALSE(c.connect(server_->port(), bearer("operator0")));
  Json hello = c.readType("hello");
  EXPECT_EQ(hello["role"], "operator");
  Json t = c.readType("telemetry");
  ASSERT_TRUE(t.contains("pose"));
  // Viewer may not drive.
  WsClient v;
  ASSERT_FALSE(v.connect(server_->port(), bearer("viewer0")));
  v.send(Json{{"type", "teleop"}, {"v", 0.5}, {"phi", 0.0}, {"id", 1}});
  EXPECT_EQ(v.readType("error")["error"]["code"], "PERMISSION_DENIED");
  // Drive 0.6 s at 20 Hz, then stop sending: within 200 ms + a tick the command is 0.
  for (int i = 0; i < 12; ++i) {
    c.send(Json{{"type", "teleop"}, {"v", 0.8}, {"phi", 0.05}});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  bool moved = false;
  for (int i = 0; i < 10 && !moved; ++i) moved = c.readType("telemetry")["command"]["v"].get<double>() > 0.1;
  EXPECT_TRUE(moved);
  const auto released = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  // Drain what queued meanwhile; the newest frames must show the dead-man stop.
  Json last;
  for (int i = 0; i < 40; ++i) {
    last = c.readType("telemetry");
    if (std::chrono::steady_clock::now() - released > std::chrono::milliseconds(450)) break;
  }
  EXPECT_EQ(last["command"]["v"].get<double>(), 0.0);
  EXPECT_EQ(last["controlLaw"]["mode"], "stop");
  EXPECT_NE(last["controlLaw"]["reason"].get<std::string>().find("dead-man"), std::string::npos);
  // The token session's lease ends with its WebSocket.
  c.ws.close(beast::websocket::close_code::normal);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_FALSE(as("viewer0", bhttp::verb::get, "/api/v1/lease").json()["held"].get<bool>());
}

TEST_F(ServerApi, LoginRateLimited) {
  int last = 0;
  for (int i = 0; i < 7; ++i) {
    last = server_->request(bhttp::verb::post, "/api/v1/auth/login", R"({"username":"admin","password":"wrongwrong"})").status;
  }
  EXPECT_EQ(last, 429);
}

}  // namespace
}  // namespace bisnav::test
