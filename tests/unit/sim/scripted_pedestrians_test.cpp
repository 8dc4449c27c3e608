// Scripted pedestrians (drivers/sim/pedestrians_scripted.hpp): stand until the car's footprint comes
// within the trigger distance, then walk the waypoints at the given speed with the waits, once;
// time-only triggers; validation against static obstacles.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/sim/pedestrians_scripted.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {
namespace {

std::vector<Vec2> carAt(double x, double y) { return {{x - 1, y - 0.6}, {x + 1, y - 0.6}, {x + 1, y + 0.6}, {x - 1, y + 0.6}}; }

CarView car(double x, double y) {
  CarView c;
  c.state.x = x;
  c.state.y = y;
  c.footprint = carAt(x, y);
  return c;
}

Pedestrian only(const ScriptedPedestrians& s) {
  std::vector<Pedestrian> v;
  s.appendActive(&v);
  EXPECT_EQ(v.size(), 1u);
  return v.empty() ? Pedestrian{} : v.front();
}

ScriptedPedestrianConfig stepIntoLane() {
  ScriptedPedestrianConfig c;
  c.start = Vec2(20.0, -3.0);
  c.waypoints = {{Vec2(20.0, 0.0), 2.0}, {Vec2(20.0, 3.0), 0.0}};
  c.speed = 1.5;
  c.trigger_point = Vec2(20.0, 0.0);
  c.trigger_within = 5.0;
  return c;
}

TEST(SimScriptedPedestrians, StandsUntilTheCarIsNearThenWalksWaitsAndWalksOn) {
  auto w = World::create(WorldSpec{});
  ASSERT_TRUE(w.ok());
  ScriptedPedestrians s({stepIntoLane()}, 500);
  const double dt = 0.05;
  double t = 0.0, car_x = 0.0;
  double t_fire = -1.0, t_in_lane = -1.0, t_leave = -1.0, t_done = -1.0;
  for (int k = 0; k < 1000; ++k) {  // car drives along y = 0 at 1 m/s; its front is at car_x + 1
    t += dt;
    car_x += 1.0 * dt;
    s.step(t, dt, **w, car(car_x, 0.0), {});
    const Pedestrian p = only(s);
    EXPECT_EQ(p.id, 500);
    if (s.phase(0) == ScriptPhase::kWaiting) {
      EXPECT_EQ(p.position, Vec2(20.0, -3.0)) << "moved before the trigger at t = " << t;
      EXPECT_EQ(p.velocity, Vec2::Zero());
      // Front at car_x + 1: the footprint is farther than 5 m from (20, 0) until car_x + 1 >= 15.
      EXPECT_LT(car_x + 1.0, 15.0 + 1e-6);
      continue;
    }
    if (t_fire < 0) {
      t_fire = t;
      EXPECT_NEAR(s.firedAt(0), t, 1e-12);
      EXPECT_NEAR(car_x + 1.0, 15.0, 0.051);  // fired as soon as the footprint came within 5 m
    }
    EXPECT_LE(std::fabs(p.position.x() - 20.0), 1e-12);  // stays on its line
    if (t_in_lane < 0 && p.position.y() >= 0.0) t_in_lane = t;
    if (t_leave < 0 && p.position.y() > 1e-9) t_leave = t;
    if (t_done < 0 && s.phase(0) == ScriptPhase::kDone) t_done = t;
  }
  ASSERT_GT(t_fire, 0.0);
  // 3 m at 1.5 m/s = 2 s to the lane centre, 2 s standing, 2 s to y = 3.
  EXPECT_NEAR(t_in_lane - t_fire, 2.0, dt + 1e-9);
  EXPECT_NEAR(t_leave - t_in_lane, 2.0, dt + 1e-9);
  EXPECT_NEAR(t_done - t_fire, 6.0, dt + 1e-9);
  const Pedestrian end = only(s);
  EXPECT_NEAR(end.position.y(), 3.0, 1e-12);
  EXPECT_EQ(end.velocity, Vec2::Zero());
}

TEST(SimScriptedPedestrians, WalkingSpeedAndVelocityAreTheScriptsAndTheTriggerFiresOnce) {
  auto w = World::create(WorldSpec{});
  ASSERT_TRUE(w.ok());
  ScriptedPedestrians s({stepIntoLane()}, 0);
  s.step(0.05, 0.05, **w, car(19.0, 0.0), {});  // car right there: fires
  Pedestrian p0 = only(s);
  EXPECT_EQ(s.phase(0), ScriptPhase::kWalking);
  EXPECT_NEAR(p0.position.y(), -3.0 + 1.5 * 0.05, 1e-12);
  EXPECT_NEAR(p0.velocity.y(), 1.5, 1e-12);
  EXPECT_NEAR(p0.velocity.x(), 0.0, 1e-12);
  // The car drives away: the script runs on anyway (a trigger is not a condition to keep walking).
  for (int k = 2; k < 400; ++k) s.step(0.05 * k, 0.05, **w, car(-100.0, 0.0), {});
  EXPECT_EQ(s.phase(0), ScriptPhase::kDone);
  EXPECT_NEAR(s.firedAt(0), 0.05, 1e-12);
  // The car comes back: nothing happens again.
  for (int k = 400; k < 500; ++k) s.step(0.05 * k, 0.05, **w, car(20.0, 3.0), {});
  EXPECT_NEAR(only(s).position.y(), 3.0, 1e-12);
}

TEST(SimScriptedPedestrians, TimeOnlyTriggerAndNotBefore) {
  auto w = World::create(WorldSpec{});
  ASSERT_TRUE(w.ok());
  ScriptedPedestrianConfig timed = stepIntoLane();
  timed.trigger_within = -1.0;  // time only
  timed.not_before = 3.0;
  ScriptedPedestrianConfig near = stepIntoLane();
  near.not_before = 3.0;  // the car is near from the start, but not before t = 3
  ScriptedPedestrians s({timed, near}, 0);
  for (int k = 1; k <= 100; ++k) {
    const double t = 0.05 * k;
    s.step(t, 0.05, **w, car(-50.0, 0.0), {});
    if (t < 3.0 - 1e-9) {
      EXPECT_EQ(s.phase(0), ScriptPhase::kWaiting) << t;
    }
  }
  EXPECT_NEAR(s.firedAt(0), 3.0, 0.051);
  EXPECT_EQ(s.phase(1), ScriptPhase::kWaiting);  // far car: the distance condition still holds it
  ScriptedPedestrians s2({near}, 0);
  for (int k = 1; k <= 100; ++k) s2.step(0.05 * k, 0.05, **w, car(20.0, 0.0), {});
  EXPECT_NEAR(s2.firedAt(0), 3.0, 0.051);
}

TEST(SimScriptedPedestrians, ValidationNamesTheLegThatCrossesAWall) {
  WorldSpec spec;
  PolygonObstacle wall;
  wall.points = {{19.0, 1.0}, {21.0, 1.0}, {21.0, 1.2}, {19.0, 1.2}};
  wall.kind = ObstacleKind::kWall;
  spec.polygons.push_back(wall);
  auto w = World::create(spec);
  ASSERT_TRUE(w.ok());
  const auto bad = ScriptedPedestrians::validateAgainst({stepIntoLane()}, **w);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("scripted pedestrian 0: leg 1"), std::string::npos) << bad.error().message;
  ScriptedPedestrianConfig ok = stepIntoLane();
  ok.waypoints.pop_back();
  EXPECT_TRUE(ScriptedPedestrians::validateAgainst({ok}, **w).ok());
}

}  // namespace
}  // namespace bisnav::sim
