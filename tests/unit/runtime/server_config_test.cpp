// loadServerConfig: backends, replan options, thread priorities (server/runtime/server_config.hpp).
#include "server/runtime/server_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace bisnav {
namespace {

Result<ServerConfig> load(const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("bisnavd-cfg-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(p) << text;
  auto r = loadServerConfig(p.string());
  std::filesystem::remove(p);
  return r;
}

const std::string kScenario = "    scenario: scenarios/x.yaml\n";

TEST(ServerConfig, DefaultsAreTheSimulatorAndRealtimeControl) {
  auto c = load("bisnavd:\n  backend:\n" + kScenario);
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_EQ(c->vehicle, "sim");
  EXPECT_EQ(c->laser, "sim");
  EXPECT_EQ(c->backend, "sim");
  EXPECT_EQ(c->control_rt_priority, 10);
  EXPECT_TRUE(c->replan_enabled);
}

TEST(ServerConfig, CanAndSickBackend) {
  auto c = load("bisnavd:\n  backend:\n    vehicle: can\n    laser: sick\n" + kScenario +
                "    can: {interface: can1, wheels_timeout_s: 0.2}\n    sick: {host: 10.0.0.2, port: 2112, scan_timeout_s: 0.3}\n");
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_EQ(c->backend, "can+sick");
  EXPECT_EQ(c->can_interface, "can1");
  EXPECT_EQ(c->can_fd, -1);
  EXPECT_DOUBLE_EQ(c->can_wheels_timeout_s, 0.2);
  EXPECT_EQ(c->sick_host, "10.0.0.2");
  EXPECT_EQ(c->sick_port, 2112);
  EXPECT_DOUBLE_EQ(c->laser_timeout_s, 0.3);
}

TEST(ServerConfig, ARearSickScanner) {
  const std::string base = "bisnavd:\n  backend:\n    vehicle: can\n    laser: sick\n" + kScenario +
                           "    can: {interface: can1}\n    sick: {host: 10.0.0.2}\n";
  auto c = load(base + "    sick_rear: {host: 10.0.0.3, port: 2113, mount: {x: -0.35, y: 0.1, yaw_deg: 180}}\n");
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_TRUE(c->sick_rear);
  EXPECT_EQ(c->sick_rear_host, "10.0.0.3");
  EXPECT_EQ(c->sick_rear_port, 2113);
  EXPECT_DOUBLE_EQ(c->sick_rear_mount_x, -0.35);
  EXPECT_DOUBLE_EQ(c->sick_rear_mount_y, 0.1);
  EXPECT_NEAR(c->sick_rear_mount_yaw, M_PI, 1e-12);
  EXPECT_FALSE(load(base)->sick_rear);
  const auto err = [](const Result<ServerConfig>& r) { return r.ok() ? std::string("accepted") : r.error().message; };
  EXPECT_NE(err(load(base + "    sick_rear: {host: 10.0.0.3}\n")).find("bisnavd.backend.sick_rear.mount"), std::string::npos);
  EXPECT_NE(err(load(base + "    sick_rear: {host: 10.0.0.2, mount: {x: -0.35, y: 0, yaw_deg: 180}}\n")).find("front scanner"),
            std::string::npos);
  EXPECT_NE(err(load(base + "    sick_rear: {host: 10.0.0.3, mount: {x: -35, y: 0, yaw_deg: 180}}\n")).find("bisnavd.backend.sick_rear.mount.x"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n" + kScenario + "    sick_rear: {host: a, mount: {x: 0, y: 0, yaw_deg: 0}}\n"))
                .find("sick_rear needs laser: sick"),
            std::string::npos);
}

TEST(ServerConfig, BadBackendsNameTheKey) {
  const auto err = [](const Result<ServerConfig>& r) { return r.ok() ? std::string("accepted") : r.error().message; };
  EXPECT_NE(err(load("bisnavd:\n  backend:\n    vehicle: can\n    laser: sim\n" + kScenario)).find("bisnavd.backend.laser: laser: sim needs vehicle: sim"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n    laser: sick\n" + kScenario)).find("bisnavd.backend.sick"), std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n    vehicle: bus\n" + kScenario)).find("bisnavd.backend.vehicle"), std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n    vehicle: can\n    laser: sick\n" + kScenario +
                     "    can: {interface: can0, fd: 3}\n    sick: {host: h}\n"))
                .find("not both"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n" + kScenario + "    can: {wheels_timeout_s: 9}\n")).find("bisnavd.backend.can.wheels_timeout_s"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n" + kScenario + "    sick: {hots: a}\n")).find("hots"), std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  control: {realtime_priority: 120}\n  backend:\n" + kScenario)).find("bisnavd.control.realtime_priority"),
            std::string::npos);
}

TEST(ServerConfig, ReplanOptions) {
  auto c = load("bisnavd:\n  backend:\n" + kScenario +
                "  planner: {nice: 12, replan: {enabled: false, deviation_max_m: 0.5, cooldown_s: 1}}\n");
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_FALSE(c->replan_enabled);
  EXPECT_DOUBLE_EQ(c->replan.deviation_max, 0.5);
  EXPECT_DOUBLE_EQ(c->replan.cooldown_s, 1.0);
  EXPECT_EQ(c->planner_nice, 12);
  auto bad = load("bisnavd:\n  backend:\n" + kScenario + "  planner: {replan: {deviation_max_m: 0}}\n");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bisnavd.planner.replan.deviation_max_m"), std::string::npos) << bad.error().message;
}

TEST(ServerConfig, ExecutionOptions) {
  auto d = load("bisnavd:\n  backend:\n" + kScenario);
  ASSERT_TRUE(d.ok()) << d.error().toString();
  EXPECT_LT(d->steer_lag_s, 0.0);  // not given: the app takes the simulated servo's steer_tau
  EXPECT_LT(d->speed_lag_s, 0.0);  // ... and speed_tau
  EXPECT_TRUE(d->static_relief);
  EXPECT_TRUE(d->crowd_detour);
  EXPECT_TRUE(d->crowd_creep);
  EXPECT_DOUBLE_EQ(d->crowd_reverse_speed, 0.3);
  EXPECT_DOUBLE_EQ(d->replan_people_margin_m, 1.0);
  EXPECT_DOUBLE_EQ(d->replan_max_reverse_m, 10.0);
  EXPECT_DOUBLE_EQ(d->planner_safety_margin_m, 0.15);
  auto c = load("bisnavd:\n  control: {actuator_lag: {steer_s: 0.12, speed_s: 0.25}, static_relief: false, crowd_detour: false, crowd_creep: false, crowd_reverse_speed: 0}\n  backend:\n" + kScenario +
                "  planner: {safety_margin_m: 0.2, replan: {people_margin_m: 0.8, max_reverse_m: 25}}\n");
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_DOUBLE_EQ(c->steer_lag_s, 0.12);
  EXPECT_DOUBLE_EQ(c->speed_lag_s, 0.25);
  EXPECT_FALSE(c->static_relief);
  EXPECT_FALSE(c->crowd_detour);
  EXPECT_FALSE(c->crowd_creep);
  EXPECT_DOUBLE_EQ(c->crowd_reverse_speed, 0.0);
  EXPECT_DOUBLE_EQ(c->planner_safety_margin_m, 0.2);
  EXPECT_DOUBLE_EQ(c->replan_people_margin_m, 0.8);
  EXPECT_DOUBLE_EQ(c->replan_max_reverse_m, 25.0);
  const auto err = [](const Result<ServerConfig>& r) { return r.ok() ? std::string("accepted") : r.error().message; };
  EXPECT_NE(err(load("bisnavd:\n  control: {crowd_reverse_speed: 3}\n  backend:\n" + kScenario)).find("bisnavd.control.crowd_reverse_speed"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  control: {actuator_lag: {steer_s: 5}}\n  backend:\n" + kScenario)).find("bisnavd.control.actuator_lag.steer_s"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  control: {actuator_lag: {speed_s: 5}}\n  backend:\n" + kScenario)).find("bisnavd.control.actuator_lag.speed_s"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  control: {actuator_lag: {brake_s: 1}}\n  backend:\n" + kScenario)).find("brake_s"), std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n" + kScenario + "  planner: {replan: {people_margin_m: -1}}\n")).find("bisnavd.planner.replan.people_margin_m"),
            std::string::npos);
  EXPECT_NE(err(load("bisnavd:\n  backend:\n" + kScenario + "  planner: {replan: {max_reverse_m: 5000}}\n")).find("bisnavd.planner.replan.max_reverse_m"),
            std::string::npos);
}

}  // namespace
}  // namespace bisnav
