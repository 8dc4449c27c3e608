// Social-force sanity (no agent passes through a wall, agents reach goals, crossers cross) and
// collision accounting (moving car hits a pedestrian = at fault; pedestrian walks into a stopped
// car = counted, not at fault; static contacts and clearances).
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/sim/collision.hpp"
#include "drivers/sim/geometry.hpp"
#include "drivers/sim/social_force.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {
namespace {

PolygonObstacle box(double x0, double y0, double x1, double y1) {
  PolygonObstacle p;
  p.points = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  p.kind = ObstacleKind::kWall;
  return p;
}

std::vector<Vec2> carAt(double x, double y) { return {{x - 1, y - 0.6}, {x + 1, y - 0.6}, {x + 1, y + 0.6}, {x - 1, y + 0.6}}; }

TEST(SimSocialForce, NoPedestrianPassesThroughAWall) {
  // A 0.2 m thin wall at x = 10 across the whole region: agents spawn and aim on both sides.
  WorldSpec s;
  s.polygons.push_back(box(9.9, -1.0, 10.1, 21.0));
  s.polygons.push_back(box(-1.0, -1.0, 21.0, -0.8));
  s.polygons.push_back(box(-1.0, 20.8, 21.0, 21.0));
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  SocialForceConfig cfg;
  cfg.count = 40;
  cfg.region_min = Vec2(0.0, 0.0);
  cfg.region_max = Vec2(20.0, 20.0);
  cfg.speed = 1.6;
  SocialForceCrowd crowd(cfg, **w, 11);
  std::vector<Pedestrian> prev, now;
  crowd.appendActive(&prev);
  CarView car;  // no car
  double moved = 0.0;
  for (int k = 0; k < 2400; ++k) {  // 2 minutes
    crowd.step(0.05 * (k + 1), 0.05, **w, car, {});
    now.clear();
    crowd.appendActive(&now);
    ASSERT_EQ(now.size(), prev.size());
    for (std::size_t i = 0; i < now.size(); ++i) {
      const bool left0 = prev[i].position.x() < 10.0, left1 = now[i].position.x() < 10.0;
      ASSERT_EQ(left0, left1) << "agent " << now[i].id << " crossed the wall at step " << k;
      ASSERT_FALSE((*w)->insideObstacle(now[i].position));
      moved += (now[i].position - prev[i].position).norm();
    }
    prev = now;
  }
  EXPECT_GT(moved / cfg.count, 60.0);  // they really walk (>= 0.5 m/s on average)
}

TEST(SimSocialForce, CrossersCrossInFrontOfTheCar) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  SocialForceConfig cfg;
  cfg.count = 20;
  cfg.region_min = Vec2(0.0, -10.0);
  cfg.region_max = Vec2(30.0, 10.0);
  cfg.aggressive_fraction = 1.0;
  SocialForceCrowd crowd(cfg, **w, 3);
  CarView car;
  car.state.x = 10.0;
  car.footprint = carAt(11.0, 0.0);
  int crossings = 0;
  std::vector<Pedestrian> prev, now;
  crowd.appendActive(&prev);
  for (int k = 0; k < 1200; ++k) {
    crowd.step(0.05 * (k + 1), 0.05, **w, car, {});
    now.clear();
    crowd.appendActive(&now);
    for (std::size_t i = 0; i < now.size(); ++i) {
      // Crossing the car's heading line (y = 0) ahead of the car (x > 12).
      if ((prev[i].position.y() < 0) != (now[i].position.y() < 0) && now[i].position.x() > 12.0 &&
          now[i].position.x() < 20.0)
        ++crossings;
    }
    prev = now;
  }
  EXPECT_GT(crossings, 20);
}

TEST(SimCollision, MovingCarHittingPedestrianIsAtFault) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  CollisionMonitor mon;
  Pedestrian p;
  p.id = 7;
  p.position = Vec2(5.0, 0.0);
  for (int k = 0; k <= 40; ++k) {  // car front moves from x = 1 to x = 5 at 1 m/s
    const double x = 0.1 * k;
    mon.update(0.1 * k, carAt(x, 0.0), 1.0, **w, {p});
  }
  EXPECT_EQ(mon.pedestrianCollisions(), 1);  // one contact episode, counted once
  EXPECT_EQ(mon.pedestrianAtFault(), 1);
  EXPECT_EQ(mon.minPedestrianClearance(), 0.0);
  ASSERT_EQ(mon.events().size(), 1u);
  EXPECT_TRUE(mon.events()[0].at_fault);
}

TEST(SimCollision, PedestrianWalkingIntoStoppedCarIsNotAtFault) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  CollisionMonitor mon;
  Pedestrian p;
  p.id = 3;
  for (int k = 0; k <= 30; ++k) {
    p.position = Vec2(0.0, 3.0 - 0.1 * k);  // walks down onto the car's left side (y = 0.6)
    mon.update(0.1 * k, carAt(0.0, 0.0), 0.0, **w, {p});
  }
  EXPECT_EQ(mon.pedestrianCollisions(), 1);
  EXPECT_EQ(mon.pedestrianAtFault(), 0);
}

TEST(SimCollision, StaticContactAndClearance) {
  WorldSpec s;
  s.polygons.push_back(box(5.0, -5.0, 6.0, 5.0));
  s.cylinders.push_back({{0.0, 3.0}, 0.5, ObstacleKind::kTree, 0.1, ""});
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  CollisionMonitor mon;
  mon.update(0.0, carAt(0.0, 0.0), 1.0, **w, {});
  EXPECT_NEAR(mon.minStaticClearance(), 3.0 - 0.5 - 0.6, 1e-9);  // tree nearer than the wall (4 m)
  EXPECT_EQ(mon.staticCollisions(), 0);
  mon.update(0.1, carAt(4.5, 0.0), 0.5, **w, {});  // front edge at x = 5.5: inside the wall
  EXPECT_EQ(mon.staticCollisions(), 1);
  EXPECT_EQ(mon.staticAtFault(), 1);
  mon.update(0.2, carAt(4.6, 0.0), 0.5, **w, {});  // same contact continues: not a new event
  EXPECT_EQ(mon.staticCollisions(), 1);
  EXPECT_EQ(mon.minStaticClearance(), 0.0);
}

}  // namespace
}  // namespace bisnav::sim
