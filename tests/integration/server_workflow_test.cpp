// The whole operator workflow through the API against a real bisnavd (simulated car park, real
// time, short distances): mapping drive by WebSocket teleop -> stop-and-save -> activate -> goal ->
// plan -> proposed path -> search again -> accept -> start -> executing (MissionRunner in the
// control thread, SLAM localisation on the saved landmarks) -> arrived; then a second mission with
// pause / resume / stop / cancel, and the 409 cases on the way.
#include <algorithm>
#include <atomic>
#include <cmath>

#include "tests/integration/server_harness.hpp"

namespace bisnav::test {
namespace {

// WsConn (server_harness.hpp) connects; this test reads in its own way.
struct Ws : WsConn {
  Json read() {
    beast::flat_buffer b;
    beast::get_lowest_layer(ws).expires_after(std::chrono::seconds(3));
    ws.read(b);
    return Json::parse(beast::buffers_to_string(b.data()));
  }
  Json readType(const std::string& type, int max = 400) {
    for (int i = 0; i < max; ++i) {
      Json j = read();
      if (j["type"] == type) return j;
    }
    return {};
  }
  void send(const Json& j) { ws.write(net::buffer(j.dump())); }
};

class Workflow : public ::testing::Test {
 protected:
  void SetUp() override {
    server_.start();
    auto login = server_.request(bhttp::verb::post, "/api/v1/auth/login", R"({"username":"admin","password":"adminpass123"})");
    ASSERT_EQ(login.status, 200) << login.body;
    const std::string cookie = login.headers["Set-Cookie"].substr(0, login.headers["Set-Cookie"].find(';'));
    const std::string csrf = login.json()["csrfToken"].get<std::string>();
    auto r = server_.request(bhttp::verb::post, "/api/v1/tokens", R"({"name":"op","role":"operator"})",
                             {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
    ASSERT_EQ(r.status, 201) << r.body;
    token_ = r.json()["token"].get<std::string>();
  }
  void TearDown() override { server_.stop(); }

  HttpResult call(bhttp::verb m, const std::string& target, const std::string& body = {}) {
    return server_.request(m, target, body, {{"Authorization", "Bearer " + token_}});
  }
  Json state() { return call(bhttp::verb::get, "/api/v1/state").json(); }
  std::string missionState() { return state()["mission"]["state"].get<std::string>(); }
  // Polls /state until pred holds or timeout_s passes; returns the last state.
  template <class Pred>
  Json waitFor(Pred pred, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    Json s;
    while (std::chrono::steady_clock::now() < until) {
      s = state();
      if (pred(s)) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return s;
  }
  Json instant(const std::string& type) {
    auto r = call(bhttp::verb::post, "/api/v1/instantActions", Json{{"actions", {{{"actionType", type}}}}}.dump());
    EXPECT_EQ(r.status, 200) << type << ": " << r.body;
    return r.json();
  }

  Server server_;
  std::string token_;
};

TEST_F(Workflow, MapGoalPlanAcceptArriveThenPauseResumeStopCancel) {
  Ws ws;
  ASSERT_TRUE(ws.connect(server_.port(), token_));
  ASSERT_EQ(ws.readType("hello")["role"], "operator");
  ws.send(Json{{"type", "subscribe"}, {"topics", {"telemetry", "avoidance"}}, {"decimation", 1}});

  // Nothing to plan on yet.
  EXPECT_EQ(call(bhttp::verb::post, "/api/v1/missions", R"({"goal":{"x":15,"y":9.5,"theta":0}})").status, 409);

  // 1. Mapping drive: ~8 m straight down the first lane by teleop at 20 Hz.
  auto m = call(bhttp::verb::post, "/api/v1/mapping/start", "{}");
  ASSERT_EQ(m.status, 200) << m.body;
  EXPECT_EQ(m.json()["mission"]["state"], "mapping") << m.body;
  const double x0 = state()["agvPosition"]["x"].get<double>();
  double best_score = 0.0;  // the car may stop where no mapped reflector is in range: keep the best
  for (int i = 0; i < 160; ++i) {
    ws.send(Json{{"type", "teleop"}, {"v", 1.0}, {"phi", 0.0}});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (i % 10 == 9) best_score = std::max(best_score, state()["agvPosition"]["localizationScore"].get<double>());
  }
  const Json after_drive = waitFor([](const Json& s) { return std::abs(s["velocity"]["vx"].get<double>()) < 0.02; }, 3.0);
  EXPECT_EQ(after_drive["operatingMode"], "MANUAL");
  const double driven = after_drive["agvPosition"]["x"].get<double>() - x0;
  EXPECT_GT(driven, 3.0) << after_drive.dump();
  EXPECT_GT(best_score, 0.0) << "SLAM runs during mapping";

  // 2. Stop-and-save: the map has an obstacle grid and landmarks, and becomes active.
  auto saved = call(bhttp::verb::post, "/api/v1/mapping/stop", R"({"mapId":"wf","save":true})");
  ASSERT_EQ(saved.status, 200) << saved.body;
  EXPECT_EQ(saved.json()["mission"]["state"], "mapReady");
  EXPECT_GE(saved.json()["map"]["landmarks"].get<int>(), 3) << saved.body;
  EXPECT_GT(saved.json()["map"]["width"].get<int>(), 0);
  auto maps = call(bhttp::verb::get, "/api/v1/maps").json();
  EXPECT_EQ(maps["active"], "wf");

  // 3. Activate (again: allowed from mapReady) and an invalid transition on the way.
  auto act = call(bhttp::verb::post, "/api/v1/maps/wf/activate");
  ASSERT_EQ(act.status, 200) << act.body;
  auto bad = call(bhttp::verb::post, "/api/v1/missions/current/accept");
  EXPECT_EQ(bad.status, 409);
  EXPECT_EQ(bad.json()["state"], "mapReady") << bad.body;
  const Json s_ready = state();
  EXPECT_TRUE(s_ready["agvPosition"]["positionInitialized"].get<bool>());

  // 4. Goal -> plan -> proposed path.
  const double gx = std::round(s_ready["agvPosition"]["x"].get<double>()) + 4.0;
  const Json goal{{"x", gx}, {"y", 10.0}, {"theta", 0.0}};
  auto plan = call(bhttp::verb::post, "/api/v1/missions", Json{{"goal", goal}, {"seed", 3}}.dump());
  ASSERT_EQ(plan.status, 200) << plan.body << " goal " << goal.dump();
  EXPECT_EQ(plan.json()["mission"]["state"], "pathProposed");
  const std::string path1 = plan.json()["path"]["pathId"].get<std::string>();
  EXPECT_GT(plan.json()["path"]["points"].size(), 2u);
  EXPECT_EQ(call(bhttp::verb::post, "/api/v1/missions/current/start").status, 409) << "start before accept";

  // 5. Search again -> another path; accept; start.
  auto again = call(bhttp::verb::post, "/api/v1/missions/current/search-again", R"({"seed":4})");
  ASSERT_EQ(again.status, 200) << again.body;
  EXPECT_EQ(again.json()["mission"]["state"], "pathProposed");
  EXPECT_NE(again.json()["path"]["pathId"].get<std::string>(), path1);
  auto acc = call(bhttp::verb::post, "/api/v1/missions/current/accept");
  ASSERT_EQ(acc.status, 200) << acc.body;
  EXPECT_EQ(acc.json()["mission"]["state"], "validated");
  auto st = call(bhttp::verb::post, "/api/v1/missions/current/start");
  ASSERT_EQ(st.status, 200) << st.body;
  EXPECT_EQ(st.json()["mission"]["state"], "executing");

  // 6. Executing: the MissionRunner's law drives; telemetry carries the law, nominal and sectors.
  Json exec = waitFor([](const Json& s) { return std::abs(s["velocity"]["vx"].get<double>()) > 0.2; }, 5.0);
  EXPECT_EQ(exec["operatingMode"], "AUTOMATIC");
  const std::string law = exec["controlLaw"]["mode"].get<std::string>();
  EXPECT_TRUE(law == "flat" || law == "ttb" || law == "frozen") << exec.dump();
  // A fresh connection (the first one has a backlog of mapping-time frames in its socket).
  Ws live;
  ASSERT_TRUE(live.connect(server_.port(), token_));
  live.send(Json{{"type", "subscribe"}, {"topics", {"telemetry", "avoidance"}}, {"decimation", 1}});
  bool saw_nominal = false, saw_sectors = false, saw_planned = false, saw_avoidance = false, saw_score = false;
  for (int i = 0; i < 80 && !(saw_nominal && saw_sectors && saw_planned && saw_avoidance && saw_score); ++i) {
    const Json f = live.read();
    if (f["type"] == "telemetry") {
      saw_nominal = saw_nominal || !f["nominal"].is_null();
      saw_sectors = saw_sectors || (f["sectors"].is_array() && f["sectors"].size() == 8);
      saw_planned = saw_planned || (f["planned"].is_object() && f["planned"].contains("v"));
      saw_score = saw_score || f["localization"]["score"].get<double>() > 0.0;
    } else if (f["type"] == "avoidance") {
      saw_avoidance = f["distribution"].contains("values") && !f["distribution"]["values"].empty();
    }
  }
  EXPECT_TRUE(saw_nominal);
  EXPECT_TRUE(saw_sectors);
  EXPECT_TRUE(saw_planned);
  EXPECT_TRUE(saw_avoidance) << "avoidance topic carries the fused distribution";
  EXPECT_TRUE(saw_score) << "localisation on the saved landmarks while executing";
  const Json arrived = waitFor([](const Json& s) { return s["mission"]["state"] == "arrived"; }, 40.0);
  ASSERT_EQ(arrived["mission"]["state"], "arrived") << arrived.dump();
  EXPECT_NEAR(arrived["agvPosition"]["x"].get<double>(), gx, 0.5);
  EXPECT_NEAR(arrived["agvPosition"]["y"].get<double>(), 10.0, 0.5);
  // The score may honestly be 0 here: the mapped reflectors (row corners at x ~ 11) are behind the
  // car and the next ones are beyond the sensor range, so only odometry carries the pose.
  EXPECT_TRUE(arrived["agvPosition"]["positionInitialized"].get<bool>());

  // 7. Second mission (2.5 m straight on, inside the mapped free space): pause, resume, stop, cancel.
  const Json back{{"x", gx + 2.5}, {"y", 10.0}, {"theta", 0.0}};
  auto plan2 = call(bhttp::verb::post, "/api/v1/missions", Json{{"goal", back}}.dump());
  ASSERT_EQ(plan2.status, 200) << plan2.body;
  ASSERT_EQ(call(bhttp::verb::post, "/api/v1/missions/current/accept").status, 200);
  ASSERT_EQ(call(bhttp::verb::post, "/api/v1/missions/current/start").status, 200);
  waitFor([](const Json& s) { return std::abs(s["velocity"]["vx"].get<double>()) > 0.1; }, 5.0);
  instant("pause");
  const Json paused = waitFor([](const Json& s) { return std::abs(s["velocity"]["vx"].get<double>()) < 0.02; }, 4.0);
  EXPECT_EQ(paused["mission"]["state"], "paused");
  EXPECT_TRUE(paused["paused"].get<bool>());
  EXPECT_EQ(paused["controlLaw"]["mode"], "stop");
  instant("resume");
  const Json resumed = waitFor([](const Json& s) { return std::abs(s["velocity"]["vx"].get<double>()) > 0.1; }, 5.0);
  EXPECT_EQ(resumed["mission"]["state"], "executing") << resumed.dump();
  instant("stop");
  const Json stopped = waitFor([](const Json& s) { return std::abs(s["velocity"]["vx"].get<double>()) < 0.02; }, 4.0);
  EXPECT_EQ(stopped["mission"]["state"], "stopped");
  EXPECT_EQ(stopped["command"]["v"].get<double>(), 0.0);
  auto cancel = call(bhttp::verb::post, "/api/v1/missions/current/cancel");
  ASSERT_EQ(cancel.status, 200) << cancel.body;
  EXPECT_EQ(cancel.json()["mission"]["state"], "mapReady");
  EXPECT_EQ(call(bhttp::verb::post, "/api/v1/missions/current/cancel").status, 409);
}

}  // namespace
}  // namespace bisnav::test
