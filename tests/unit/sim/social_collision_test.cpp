// Social-force sanity (no agent passes through a wall, agents reach goals, crossers cross) and
// collision accounting (moving car hits a pedestrian = at fault; pedestrian walks into a stopped
// car = counted, not at fault; static contacts and clearances).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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

// The same 2 m x 1.2 m car centred at (x, y) with heading th.
std::vector<Vec2> carPose(double x, double y, double th) {
  std::vector<Vec2> out;
  const double c = std::cos(th), s = std::sin(th);
  for (const Vec2& v : carAt(0.0, 0.0)) out.emplace_back(x + c * v.x() - s * v.y(), y + s * v.x() + c * v.y());
  return out;
}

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

// 20 crossers (every agent aggressive) in an open 30 m x 20 m region round a car standing at x 10..12,
// y -0.6..0.6: visit(car, prev, now) after each of `steps` 50 ms steps; returns the steps the car's
// body refused, and how many of those were taken along the body instead.
struct BodySteps {
  std::size_t refused = 0;
  std::size_t slid = 0;
};
template <class Visit>
BodySteps crossersRoundAStoppedCar(int steps, Visit visit) {
  WorldSpec s;
  auto w = World::create(s);
  if (!w.ok()) {
    ADD_FAILURE() << "empty world not created";
    return {};
  }
  SocialForceConfig cfg;
  cfg.count = 20;
  cfg.region_min = Vec2(0.0, -10.0);
  cfg.region_max = Vec2(30.0, 10.0);
  cfg.aggressive_fraction = 1.0;
  SocialForceCrowd crowd(cfg, **w, 3);
  CarView car;
  car.state.x = 10.0;
  car.footprint = carAt(11.0, 0.0);
  std::vector<Pedestrian> prev, now;
  crowd.appendActive(&prev);
  for (int k = 0; k < steps; ++k) {
    crowd.step(0.05 * (k + 1), 0.05, **w, car, {});
    now.clear();
    crowd.appendActive(&now);
    visit(car, prev, now);
    prev = now;
  }
  return {crowd.carRefusedSteps(), crowd.carSlidSteps()};
}

TEST(SimSocialForce, CrossersCrossInFrontOfTheCar) {
  int crossings = 0;
  crossersRoundAStoppedCar(1200, [&](const CarView&, const std::vector<Pedestrian>& prev, const std::vector<Pedestrian>& now) {
    for (std::size_t i = 0; i < now.size(); ++i) {
      // Crossing the car's heading line (y = 0) ahead of the car (x > 12).
      if ((prev[i].position.y() < 0) != (now[i].position.y() < 0) && now[i].position.x() > 12.0 &&
          now[i].position.x() < 20.0)
        ++crossings;
    }
  });
  EXPECT_GT(crossings, 20);
}

// Crossers ignore the car's repulsion but not its body: round a stopped car for 2 minutes, no agent's
// disc ever enters the footprint, and none ever steps deeper into it (the former model let them walk
// straight through: exec_aggressive seeds 18, 19, session 13).
TEST(SimSocialForce, CrossersDoNotWalkThroughTheCar) {
  double deepest = 0.0;
  int touching = 0;
  const std::size_t refused = crossersRoundAStoppedCar(
      2400, [&](const CarView& car, const std::vector<Pedestrian>& prev, const std::vector<Pedestrian>& now) {
        for (std::size_t i = 0; i < now.size(); ++i) {
          const double d = polygonCircleDistance(car.footprint, now[i].position, now[i].radius);
          const double d_prev = polygonCircleDistance(car.footprint, prev[i].position, prev[i].radius);
          if (d < 0.0) {
            ++touching;
            EXPECT_GE(d, d_prev - 1e-9) << "agent " << now[i].id << " stepped deeper into the car";
          }
          deepest = std::min(deepest, d);
        }
      }).refused;
  EXPECT_GT(refused, 0u);        // they do walk at it (they ignore it)
  EXPECT_GE(deepest, -1e-9);     // never inside: from outside, a step into the body is not taken
  std::printf("CAR BODY: %zu steps into the stopped car not taken as they were, %d agent-ticks touching\n", refused,
              touching);
}

// A crosser whose way runs into the stopped car goes round it: most steps the body refuses are taken
// along it instead, and agents touching the body keep walking (session 14; before, every such step was
// refused and crossers stood pressed to the bumper until their patience ran out, 5-10 s in
// exec_aggressive, blocking the car's way).
TEST(SimSocialForce, CrossersSlideAlongTheCarsBody) {
  int at_body = 0, walking_at_body = 0;
  const BodySteps steps = crossersRoundAStoppedCar(
      2400, [&](const CarView& car, const std::vector<Pedestrian>& prev, const std::vector<Pedestrian>& now) {
        for (std::size_t i = 0; i < now.size(); ++i) {
          if (polygonCircleDistance(car.footprint, prev[i].position, prev[i].radius) > 0.05 ||
              polygonCircleDistance(car.footprint, now[i].position, now[i].radius) > 0.05)
            continue;
          ++at_body;
          if ((now[i].position - prev[i].position).norm() > 0.3 * 0.05) ++walking_at_body;
        }
      });
  ASSERT_GT(steps.refused, 0u);
  EXPECT_GT(steps.slid, steps.refused / 2);
  EXPECT_GT(at_body, 0);
  EXPECT_GT(walking_at_body, at_body / 2);  // >= 0.3 m/s along the body
  std::printf("CAR BODY: %zu of %zu refused steps slid; %d of %d agent-ticks at the body walking\n", steps.slid,
              steps.refused, walking_at_body, at_body);
}

// A 1.6 m corridor (y in [0, 1.6]) closed at x = 10 by a stopped car across it: agents whose goal lies
// beyond the car press against its repulsion, the model's local minimum. With patience they give the
// goal up and walk away; without it (stuck_s = 0) they stand pinned at the car for the whole run.
TEST(SimSocialForce, AHeldAgentGivesItsGoalUp) {
  WorldSpec s;
  s.polygons.push_back(box(-1.0, -1.0, 21.0, -0.2));
  s.polygons.push_back(box(-1.0, 1.8, 21.0, 2.6));
  s.polygons.push_back(box(-1.2, -1.0, -0.4, 2.6));
  s.polygons.push_back(box(20.4, -1.0, 21.2, 2.6));
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  CarView car;
  car.state.x = 10.0;
  car.state.y = 0.8;
  car.state.theta = M_PI / 2;
  car.footprint = carPose(10.0, 0.8, M_PI / 2);  // 1.2 m wide along x, 2 m across the corridor
  // The longest time any agent stays near the car (< 1 m from its faces) and slower than 0.15 m/s without
  // a break, over 2 minutes.
  auto longestPinned = [&](double stuck_s, std::size_t* give_ups) {
    SocialForceConfig cfg;
    cfg.count = 8;
    cfg.region_min = Vec2(0.5, 0.4);
    cfg.region_max = Vec2(19.5, 1.2);
    cfg.stuck_s = stuck_s;
    SocialForceCrowd crowd(cfg, **w, 5);
    std::vector<double> run(static_cast<std::size_t>(cfg.count), 0.0);
    double longest = 0.0;
    std::vector<Pedestrian> now;
    for (int k = 0; k < 2400; ++k) {
      crowd.step(0.05 * (k + 1), 0.05, **w, car, {});
      now.clear();
      crowd.appendActive(&now);
      for (std::size_t i = 0; i < now.size(); ++i) {
        EXPECT_FALSE((*w)->insideObstacle(now[i].position));
        const bool pinned = std::fabs(now[i].position.x() - 10.0) < 0.6 + 1.0 && now[i].velocity.norm() < 0.15;
        run[i] = pinned ? run[i] + 0.05 : 0.0;
        longest = std::max(longest, run[i]);
      }
    }
    *give_ups = crowd.giveUps();
    return longest;
  };
  std::size_t g_off = 0, g_on = 0;
  const double off = longestPinned(0.0, &g_off);
  const double on = longestPinned(3.0, &g_on);
  std::printf("PATIENCE: longest time an agent stood pinned at the car in 120 s: %.1f s without, %.1f s with (%zu goals given up)\n",
              off, on, g_on);
  EXPECT_EQ(g_off, 0u);
  EXPECT_GT(off, 60.0);  // without patience an agent stands pinned at the car for minutes
  EXPECT_GT(g_on, 0u);
  EXPECT_LT(on, 8.0);    // with it, a few seconds: the patience and the turn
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

TEST(SimCollision, AtFaultWithAPedestrianWhoJustAppearedIsCountedAsFresh) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  // Standing ahead from t = 0; the front (x + 1) reaches his disc (5 - 0.25) at t = 3.75-3.8 s: at fault, not fresh.
  CollisionMonitor seen;
  Pedestrian p;
  p.id = 7;
  p.position = Vec2(5.0, 0.0);
  for (int k = 0; k <= 40; ++k) seen.update(0.1 * k, carAt(0.1 * k, 0.0), 1.0, **w, {p});
  EXPECT_EQ(seen.pedestrianAtFault(), 1);
  EXPECT_EQ(seen.pedestrianAtFaultFresh(), 0);
  ASSERT_EQ(seen.events().size(), 1u);
  EXPECT_NEAR(seen.events()[0].pedestrian_present_s, 3.8, 0.06);
  // The same pedestrian appears (a replay restarting its track: a 3 m jump) 0.3 m ahead of the front.
  CollisionMonitor fresh;
  for (int k = 0; k <= 40; ++k) {
    p.position = k < 20 ? Vec2(8.0, 3.0) : Vec2(3.3, 0.0);
    fresh.update(0.1 * k, carAt(0.1 * k, 0.0), 1.0, **w, {p});
  }
  EXPECT_EQ(fresh.pedestrianAtFault(), 1);
  EXPECT_EQ(fresh.pedestrianAtFaultFresh(), 1);
  EXPECT_LT(fresh.events()[0].pedestrian_present_s, 0.5);
}

TEST(SimCollision, AtFaultWithAPedestrianNoBeamReturnedFromSinceHeAppearedIsCountedAsUnseen) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  Pedestrian p;
  p.id = 7;
  // The car's front (x + 1) reaches his disc at t = 3.75-3.8 s; a laser return at `seen_at` (< 0: none);
  // `jump_at` > 0: he reappears there (a replay restarting: a 3 m jump and back).
  auto run = [&](double seen_at, double jump_at) {
    CollisionMonitor mon;
    for (int k = 0; k <= 40; ++k) {
      const double t = 0.1 * k;
      p.position = jump_at > 0.0 && std::fabs(t - jump_at) < 0.05 ? Vec2(8.0, 3.0) : Vec2(5.0, 0.0);
      mon.update(t, carAt(t, 0.0), 1.0, **w, {p});
      if (seen_at >= 0.0 && std::fabs(t - seen_at) < 0.05) mon.markObserved({3, 7}, t);
    }
    return mon;
  };
  const CollisionMonitor never = run(-1.0, 0.0);
  EXPECT_EQ(never.pedestrianAtFault(), 1);
  EXPECT_EQ(never.pedestrianAtFaultUnseen(), 1);
  ASSERT_EQ(never.events().size(), 1u);
  EXPECT_EQ(never.events()[0].observed_before_s, -1.0);
  const CollisionMonitor seen = run(1.0, 0.0);
  EXPECT_EQ(seen.pedestrianAtFault(), 1);
  EXPECT_EQ(seen.pedestrianAtFaultUnseen(), 0);
  EXPECT_NEAR(seen.events()[0].observed_before_s, 2.8, 0.06);
  // Seen at 1 s, then (re)appeared at 2.1 s: the sighting was of his former appearance.
  const CollisionMonitor again = run(1.0, 2.0);
  EXPECT_EQ(again.pedestrianAtFault(), 1);
  EXPECT_EQ(again.pedestrianAtFaultUnseen(), 1);
  EXPECT_EQ(again.pedestrianAtFaultFresh(), 1);
}

TEST(SimCollision, AtFaultInsideTheStoppingEnvelopeIsCountedAsWithinStopping) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  // Car at 1 m/s, a = 0.8 m/s^2: braking distance 0.625 m, braking time 1.25 s.
  const auto run = [&](Vec2 appear_at, double appear_t, double decel) {
    CollisionMonitor mon;
    mon.setStoppingDecel(decel);
    Pedestrian p;
    p.id = 3;
    for (int k = 0; k <= 60; ++k) {
      const double t = 0.1 * k;
      if (t + 1e-9 < appear_t) {
        mon.update(t, carAt(t, 0.0), 1.0, **w, {});
      } else {
        p.position = appear_at;
        mon.update(t, carAt(t, 0.0), 1.0, **w, {p});
      }
    }
    return mon;
  };
  // Appears standing 0.3 m ahead of the front (x + 1 = 3 at t = 2; radius 0.25): inside the envelope,
  // contact 0.3 s later.
  CollisionMonitor in = run(Vec2(3.55, 0.0), 2.0, 0.8);
  ASSERT_EQ(in.pedestrianAtFault(), 1);
  EXPECT_EQ(in.pedestrianAtFaultWithinStopping(), 1);
  ASSERT_EQ(in.events().size(), 1u);
  EXPECT_TRUE(in.events()[0].within_stopping);
  EXPECT_NEAR(in.events()[0].appeared_distance_m, 0.3, 1e-9);
  EXPECT_NEAR(in.events()[0].appeared_car_speed, 1.0, 1e-12);
  // Appears 1.0 m ahead: beyond the braking distance, so braking at once would have stopped the car:
  // at fault and NOT within stopping (still fresh: present 1.0 s).
  CollisionMonitor out = run(Vec2(4.25, 0.0), 2.0, 0.8);
  ASSERT_EQ(out.pedestrianAtFault(), 1);
  EXPECT_EQ(out.pedestrianAtFaultWithinStopping(), 0);
  EXPECT_EQ(out.pedestrianAtFaultFresh(), 1);
  // Off (no decel given): never counted.
  EXPECT_EQ(run(Vec2(3.55, 0.0), 2.0, 0.0).pedestrianAtFaultWithinStopping(), 0);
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

TEST(SimCollision, PedestrianWalkingIntoTheSideOfACarDrivingStraightIsNotAtFault) {
  // The car drives along x at 1 m/s; a pedestrian at x = 2 walks down (-y) at 1 m/s onto its left
  // side (y = 0.6 + r): the car's side moves parallel to itself, the pedestrian closed the gap.
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  CollisionMonitor mon;
  Pedestrian p;
  p.id = 5;
  p.velocity = Vec2(0.0, -1.0);
  for (int k = 0; k <= 60; ++k) {  // contact at t = 2.15 s (y = 0.85), the car spans x 1.15..3.15
    const double t = 0.05 * k;
    p.position = Vec2(2.0, 3.0 - t);
    mon.update(t, carAt(t, 0.0), 1.0, **w, {p});
  }
  ASSERT_EQ(mon.pedestrianCollisions(), 1);
  EXPECT_EQ(mon.pedestrianAtFault(), 0);
  EXPECT_EQ(mon.pedestrianWhileMoving(), 1);  // the former rule blamed the car
  const CollisionEvent& e = mon.events()[0];
  EXPECT_FALSE(e.at_fault);
  EXPECT_TRUE(e.while_moving);
  EXPECT_NEAR(e.car_closing_speed, 0.0, 1e-9);
  EXPECT_NEAR(e.pedestrian_closing_speed, 1.0, 1e-9);
  EXPECT_NEAR(e.normal.y(), 1.0, 1e-9);
}

TEST(SimCollision, CarDrivingIntoAStandingPedestrianIsAtFaultInReverseToo) {
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  CollisionMonitor mon;
  Pedestrian p;
  p.id = 9;
  p.position = Vec2(-4.0, 0.0);
  for (int k = 0; k <= 130; ++k) {  // reversing at 0.5 m/s: the rear edge (x - 1) reaches x = -3.75 at 5.5 s
    const double t = 0.05 * k;
    mon.update(t, carAt(-0.5 * t, 0.0), -0.5, **w, {p});
  }
  ASSERT_EQ(mon.pedestrianCollisions(), 1);
  EXPECT_EQ(mon.pedestrianAtFault(), 1);
  EXPECT_NEAR(mon.events()[0].car_closing_speed, 0.5, 1e-9);
  EXPECT_NEAR(mon.events()[0].normal.x(), -1.0, 1e-9);
}

TEST(SimCollision, CarTurningItsRearCornerIntoAPedestrianIsAtFault) {
  // A bi-steered car turns left about the centre (0, 2.5) at 0.4 rad/s (1 m/s at its centre):
  // its rear-right part swings out (-y) into a pedestrian standing still just right of it.
  WorldSpec s;
  auto w = World::create(s);
  ASSERT_TRUE(w.ok());
  const Vec2 centre(0.0, 2.5);
  const double omega = 0.4;
  Pedestrian p;
  p.id = 4;
  // Standing on the arc the rear-right corner (radius 3.257 m about the centre) sweeps, 0.3 rad
  // ahead of it, at 3.42 m from the centre: 0.07 m clear of the right side (3.1 m) at the start.
  const double beta = std::atan2(-3.1, -1.0) + 0.3;
  p.position = centre + 3.42 * Vec2(std::cos(beta), std::sin(beta));
  CollisionMonitor mon;
  for (int k = 0; k <= 40 && mon.pedestrianCollisions() == 0; ++k) {
    const double th = omega * 0.05 * k;
    const Vec2 c = centre + Vec2(2.5 * std::sin(th), -2.5 * std::cos(th));
    mon.update(0.05 * k, carPose(c.x(), c.y(), th), 1.0, **w, {p});
  }
  ASSERT_EQ(mon.pedestrianCollisions(), 1);
  EXPECT_EQ(mon.pedestrianAtFault(), 1);
  EXPECT_GT(mon.events()[0].car_closing_speed, 0.05);
  EXPECT_EQ(mon.events()[0].pedestrian_closing_speed, 0.0);
  // Driving straight instead, the same pedestrian is never touched.
  CollisionMonitor straight;
  for (int k = 0; k <= 40; ++k) straight.update(0.05 * k, carAt(0.05 * k, 0.0), 1.0, **w, {p});
  EXPECT_EQ(straight.pedestrianCollisions(), 0);
}

TEST(SimCollision, FootprintPointVelocityOfARigidRotation) {
  // Rotation about the origin at 1 rad/s: the point (2, 0) moves at (0, 2).
  const std::vector<Vec2> a = carPose(2.0, 0.0, 0.0);
  const double dt = 1e-4;
  std::vector<Vec2> b;
  for (const Vec2& v : a) b.emplace_back(std::cos(dt) * v.x() - std::sin(dt) * v.y(), std::sin(dt) * v.x() + std::cos(dt) * v.y());
  const Vec2 u = footprintPointVelocity(a, b, Vec2(2.0 * std::cos(dt), 2.0 * std::sin(dt)), dt);
  EXPECT_NEAR(u.x(), 0.0, 1e-3);
  EXPECT_NEAR(u.y(), 2.0, 1e-3);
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
