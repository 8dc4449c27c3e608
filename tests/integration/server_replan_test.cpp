// Replanning in bisnavd (issue 7): the MissionRunner's ReplanMonitor requests, the planner worker
// plans from the current state to the same goal on the current obstacle map (stored grid + recent
// laser hits) without blocking the control thread, the runner switches to the new trajectory, and
// the replans show in /state (mission.replans, mission.lastReplan), on the WebSocket ("replan"
// events) and in /metrics (bisnav_replans_total). The trigger is made to fire on purpose: the
// deviation threshold is set to 1 cm (the monitor itself is unit tested in tests/unit/control).
// Switch-over without a jerk: across the whole run, consecutive commands speed up by at most what
// the vehicle's acceleration limit allows in one tick (slow down within the limiter's braking bound:
// a plan handed over at the request's speed may brake a car that sped up meanwhile), and no control
// tick is missed.
#include <algorithm>
#include <cmath>

#include "tests/integration/server_harness.hpp"

namespace bisnav::test {
namespace {

TEST(ServerReplan, ReplansAreWiredToThePlannerWorkerAndSwitchSmoothly) {
  Server server;
  // The control period pinned: the limiter's bounds are per tick (|dv| <= a dt with dt the period).
  constexpr double kPeriod = 0.05;
  server.start(ServerOptions{"", "  planner: {replan: {deviation_max_m: 0.01, cooldown_s: 1.5}}\n  control: {period_s: 0.05}\n"});
  const std::string token = makeToken(server, "operator");
  ASSERT_FALSE(token.empty());
  const auto call = [&](bhttp::verb m, const std::string& target, const std::string& body = {}) {
    return server.request(m, target, body, {{"Authorization", "Bearer " + token}});
  };
  const auto state = [&] { return call(bhttp::verb::get, "/api/v1/state").json(); };
  WsConn ws;  // teleop only (its telemetry queue overflows and drops on the server side)
  ASSERT_TRUE(ws.connect(server.port(), token));

  // A map: a short mapping drive down the lane by teleop, stop-and-save.
  ASSERT_EQ(call(bhttp::verb::post, "/api/v1/mapping/start", "{}").status, 200);
  for (int i = 0; i < 160; ++i) {
    ws.send(Json{{"type", "teleop"}, {"v", 1.0}, {"phi", 0.0}});
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));  // the car stops (dead-man)
  auto saved = call(bhttp::verb::post, "/api/v1/mapping/stop", R"({"mapId":"rp","save":true})");
  ASSERT_EQ(saved.status, 200) << saved.body;

  // The grid route is served from a cache keyed by map id + checksum; an upload invalidates it.
  {
    const auto metric = [&](const std::string& name) {
      const std::string m = call(bhttp::verb::get, "/metrics").body;
      const auto p = m.find(name + " ");
      return p == std::string::npos ? -1.0 : std::stod(m.substr(p + name.size() + 1));
    };
    const std::string hit = "bisnav_map_grid_cache_total{result=\"hit\"}", miss = "bisnav_map_grid_cache_total{result=\"miss\"}";
    const double h0 = metric(hit), m0 = metric(miss);
    const auto g1 = call(bhttp::verb::get, "/api/v1/maps/rp/grid");
    const auto g2 = call(bhttp::verb::get, "/api/v1/maps/rp/grid");
    ASSERT_EQ(g1.status, 200);
    EXPECT_EQ(g1.body, g2.body);
    EXPECT_EQ(metric(miss), m0 + 1);
    EXPECT_EQ(metric(hit), h0 + 1);
    const std::string admin = makeToken(server, "admin");
    const auto archive = call(bhttp::verb::get, "/api/v1/maps/rp/download");
    ASSERT_EQ(archive.status, 200);
    auto up = server.request(bhttp::verb::put, "/api/v1/maps/rp", archive.body,
                             {{"Authorization", "Bearer " + admin}, {"Content-Type", "application/octet-stream"}});
    ASSERT_EQ(up.status, 201) << up.body;
    const auto g3 = call(bhttp::verb::get, "/api/v1/maps/rp/grid");
    ASSERT_EQ(g3.status, 200);
    EXPECT_EQ(metric(miss), m0 + 2) << "the upload dropped the cached grid";
    EXPECT_EQ(g3.json()["cells"], g1.json()["cells"]);
  }

  const Json s0 = state();
  const double gx = std::round(s0["agvPosition"]["x"].get<double>()) + 4.0;
  auto plan = call(bhttp::verb::post, "/api/v1/missions", Json{{"goal", {{"x", gx}, {"y", 10.0}, {"theta", 0.0}}}, {"seed", 3}}.dump());
  ASSERT_EQ(plan.status, 200) << plan.body;
  const std::string path0 = plan.json()["path"]["pathId"].get<std::string>();
  ASSERT_EQ(call(bhttp::verb::post, "/api/v1/missions/current/accept").status, 200);
  const auto fact = call(bhttp::verb::get, "/api/v1/factsheet").json();
  const double a_max = fact["physicalParameters"]["accelerationMax"].get<double>();

  // A fresh socket for the executing phase (the first one has mapping-time frames queued).
  WsConn live;
  ASSERT_TRUE(live.connect(server.port(), token));
  live.send(Json{{"type", "subscribe"}, {"topics", {"telemetry"}}, {"decimation", 1}});
  ASSERT_EQ(call(bhttp::verb::post, "/api/v1/missions/current/start").status, 200);

  int replan_events = 0, switched_events = 0, planning_events = 0;
  bool saw_replanning_state = false;
  std::vector<std::string> path_ids;
  double prev_v = 0.0, max_up_rate = 0.0, max_down_rate = 0.0;
  std::uint64_t prev_seq = 0;
  std::uint64_t missed0 = ~0ull, missed1 = 0;
  std::string final_state;
  double second_switch_t = -1.0, first_replan_t = 0.0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(45);
  while (std::chrono::steady_clock::now() < until) {
    const Json j = live.read();
    if (j.is_null()) break;
    if (j["type"] == "replan") {
      if (replan_events == 0) first_replan_t = j["replan"]["t"].get<double>();
      ++replan_events;
      if (j["replan"]["status"] == "planning") ++planning_events;
      if (j["replan"]["status"] == "switched") {
        ++switched_events;
        path_ids.push_back(j["replan"]["pathId"].get<std::string>());
      }
    } else if (j["type"] == "telemetry") {
      const double v = j["command"]["v"].get<double>(), t = j["t"].get<double>();
      const auto seq = j["seq"].get<std::uint64_t>();
      if (prev_seq > 0 && seq > prev_seq) {
        // Speeding up is held to the vehicle's a_max, slowing down to the limiter's braking bound, per
        // control tick (the frames' sequence numbers; their wall-clock stamps carry the thread's wake-up
        // jitter, which the limiter's fixed-period bound does not see).
        const double rate = std::abs(v - prev_v) / (static_cast<double>(seq - prev_seq) * kPeriod);
        const bool up = std::abs(v) > std::abs(prev_v) && v * prev_v >= 0.0;
        (up ? max_up_rate : max_down_rate) = std::max(up ? max_up_rate : max_down_rate, rate);
      }
      prev_v = v, prev_seq = seq;
      const auto missed = j["diagnostics"]["missedTicks"].get<std::uint64_t>();
      if (missed0 == ~0ull) missed0 = missed;
      missed1 = missed;
      const std::string ms = j["mission"]["state"].get<std::string>();
      saw_replanning_state = saw_replanning_state || ms == "replanning";
      if (switched_events >= 2 && second_switch_t < 0.0) second_switch_t = t;
      if (ms == "arrived" || ms == "stopped" || ms == "mapReady") {
        final_state = ms;
        if (switched_events > 0) break;
      }
      if (second_switch_t >= 0.0 && t > second_switch_t + 3.0) break;  // 3 s of driving after two switch-overs
    }
  }
  const Json s = state();
  const std::string metrics = call(bhttp::verb::get, "/metrics").body;
  const double a_brake = std::max(2.5 * a_max, 1.5);  // limitTableFrom (command_limiter.hpp)
  std::printf("REPLAN: %d replan events, %d switched, final mission state %s, max |dv/dt| of the command speeding up "
              "%.2f m/s^2 (a_max %.2f), slowing down %.2f (a_brake %.2f), missed ticks %llu; lastReplan %s\n",
              replan_events, switched_events, s["mission"]["state"].get<std::string>().c_str(), max_up_rate, a_max,
              max_down_rate, a_brake,
              static_cast<unsigned long long>(missed1 - missed0), s["mission"]["lastReplan"].dump().c_str());
  EXPECT_GE(replan_events, 2) << "each replan announces itself (planning) and its outcome";
  EXPECT_GE(switched_events, 1) << "at least one replan produced a new trajectory";
  // The "planning" event is sent right after the workflow entered `replanning`; the state itself may
  // last less than a tick (a 7 ms replan) and so be coalesced out of the telemetry frames.
  EXPECT_GE(planning_events, 1) << "the workflow passes through replanning";
  std::printf("REPLAN: replanning state seen in telemetry: %s\n", saw_replanning_state ? "yes" : "no (shorter than a tick)");
  for (const auto& id : path_ids) EXPECT_NE(id, path0);
  EXPECT_GE(s["mission"]["replans"].get<int>(), 1) << s.dump();
  ASSERT_TRUE(s["mission"]["lastReplan"].is_object()) << s.dump();
  EXPECT_NE(metrics.find("bisnav_replans_total{result=\"requested\"}"), std::string::npos);
  EXPECT_EQ(metrics.find("bisnav_replans_total{result=\"switched\"} 0\n"), std::string::npos) << metrics;
  EXPECT_LE(max_up_rate, a_max * 1.05 + 0.05) << "a speed burst at a switch-over (command speed-up step larger than a_max dt)";
  EXPECT_LE(max_down_rate, a_brake * 1.05 + 0.05) << "a braking step beyond the limiter's bound";
  EXPECT_EQ(missed1 - missed0, 0u) << "the control thread missed ticks while the planner worker replanned";
  // At most one switch-over per cooldown (1.5 s) however often the monitor fires.
  const double exec_s = s["mission"]["lastReplan"]["t"].get<double>() - first_replan_t;
  EXPECT_LE(switched_events, 1 + static_cast<int>(exec_s / 1.5) + 1) << "switch-overs in " << exec_s << " s";
  server.stop();
}

}  // namespace
}  // namespace bisnav::test
