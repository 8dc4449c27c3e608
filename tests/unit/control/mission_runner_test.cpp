// The mission runner's tick pipeline on the kinematic model (no simulator): tracking to the goal,
// stale inputs -> stop with a reason, avoidance stop in front of an obstacle, replan request and a
// jerk-free hand-over, and ZERO heap allocations in the tick after start-up (counting operator new).
#include "server/runtime/mission_runner.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "navigation/mapping/distance_field.hpp"
#include "tests/unit/control/control_test_util.hpp"

// ---- counting allocator (whole test binary) ----
// GCC 12 flags free() in a replaced operator delete as mismatched once inlined into std::allocator: a
// false positive for a replacement pair that uses malloc/free consistently.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
namespace {
std::atomic<bool> g_count{false};
std::atomic<long> g_allocs{0};
}  // namespace
void* operator new(std::size_t n) {
  if (g_count.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace bisnav {
namespace {

// Perfect odometry of a kinematic car, and a laser seeing an optional disc obstacle (map frame).
struct Rig {
  std::shared_ptr<const VehicleModel> m = test::model(-1.0, 0.35);
  VehicleState truth;
  ManualClock clock;
  OdometrySample odo;
  OdometryPose odo_pose;
  LaserScan scan;
  Vec2 obstacle = Vec2(1e6, 1e6);
  double wall_x = 1e6;  // a wall across the lane at x = wall_x (map frame)
  double side_y = 1e6;  // walls along the lane at y = +-side_y (map frame)

  Rig() {
    scan.angle_min = -M_PI / 2;
    scan.angle_increment = M_PI / 360;
    scan.ranges.assign(361, std::nanf(""));
    scan.vehicle_from_laser = m->params().vehicle_from_laser;
  }
  void sense(double t) {
    odo.stamp = t;
    odo.phi = truth.phi;
    odo.v_rear_left = odo.v_rear_right = truth.v * std::cos(truth.phi) / std::cos(m->rearSteer(truth.phi));
    odo_pose.stamp = t;
    odo_pose.odom_from_vehicle = truth.pose();
    scan.stamp = t;
    const Pose2 map_from_laser = truth.pose() * scan.vehicle_from_laser;
    const Vec2 p = map_from_laser.inverse() * obstacle;
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double a = scan.angle(i);
      const Vec2 u(std::cos(a), std::sin(a));
      const double b = u.dot(p), c = p.squaredNorm() - 0.09;
      const double disc = b * b - c;
      scan.ranges[i] = (disc >= 0 && b > 0) ? static_cast<float>(b - std::sqrt(disc)) : std::nanf("");
      const double ca = std::cos(map_from_laser.theta + a);
      if (ca > 1e-6) {
        const double r = (wall_x - map_from_laser.x) / ca;
        if (r > 0 && r < 50 && !(scan.ranges[i] < r)) scan.ranges[i] = static_cast<float>(r);
      }
      const double sa = std::sin(map_from_laser.theta + a);
      if (std::fabs(sa) > 1e-6) {
        const double r = ((sa > 0 ? side_y : -side_y) - map_from_laser.y) / sa;
        if (r > 0 && r < 50 && !(scan.ranges[i] < r)) scan.ranges[i] = static_cast<float>(r);
      }
    }
  }
  // Actuation: steering servo at the command's rate (the limiter already bounds it), speed as commanded.
  void act(const Command& c, double dt) {
    const double phi_dot = (c.phi - truth.phi) / dt;
    truth.v = c.v;
    truth = m->step(truth, c.v, phi_dot, dt);
    truth.v = c.v;
  }
};

// Along +x (direction 1) or backwards along -x (direction -1), heading 0.
Trajectory straightPlan(const VehicleModel& m, double length_abs, double v, int direction = 1) {
  // Smooth start and stop: s(t) = length * alpha(t / T), alpha = 10u^3 - 15u^4 + 6u^5 (tech-notes §6.3).
  const double T = 1.875 * length_abs / v;
  const double length = direction * length_abs;
  auto a0 = [](double u) { return u * u * u * (10 - 15 * u + 6 * u * u); };
  auto a1 = [](double u) { return 30 * u * u * (1 - u) * (1 - u); };
  auto a2 = [](double u) { return 60 * u * (1 - u) * (1 - 2 * u); };
  auto a3 = [](double u) { return 60 * (1 - 6 * u + 6 * u * u); };
  test::FlatLaw law{[=](double t) { return Vec2(length * a0(std::clamp(t / T, 0.0, 1.0)), 0.0); },
                    [=](double t) { return Vec2(length / T * a1(std::clamp(t / T, 0.0, 1.0)), 0.0); },
                    [=](double t) { return Vec2(length / (T * T) * a2(std::clamp(t / T, 0.0, 1.0)), 0.0); },
                    [=](double t) { return Vec2(length / (T * T * T) * a3(std::clamp(t / T, 0.0, 1.0)), 0.0); }, direction};
  auto tr = test::sampleTrajectory(m, law, T, 0.05);
  for (auto& s : tr.samples) s.state.theta = 0.0;
  tr.id = 7;
  return tr;
}

// Marks occupied every cell of `g` whose centre satisfies `occupied` (map frame).
template <class Occupied>
void markWhere(OccupancyGrid& g, Occupied occupied) {
  for (int r = 0; r < g.geometry.height; ++r)
    for (int c = 0; c < g.geometry.width; ++c)
      if (occupied(g.geometry.cellCentre(c, r))) g.cells[g.geometry.index(c, r)] = OccupancyGrid::kOccupied;
}

// A free grid of width x height cells of `resolution` m from `origin`, with markWhere(occupied).
template <class Occupied>
OccupancyGrid gridWhere(const Vec2& origin, double resolution, int width, int height, Occupied occupied) {
  OccupancyGrid g;
  g.geometry.origin = origin;
  g.geometry.resolution = resolution;
  g.geometry.width = width;
  g.geometry.height = height;
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kFree);
  markWhere(g, occupied);
  return g;
}

MissionRunnerOptions optionsTo(double x) {
  MissionRunnerOptions o;
  o.goal = Pose2{x - 0.6, 0.0, 0.0};  // R is L/2 behind H
  o.limits.phi_max = 0.35;
  return o;
}

TEST(MissionRunner, TracksAStraightPlanToTheGoalInFlatMode) {
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.05), 0.0, 0.0, 0.0);
  const double dt = 0.05;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), optionsTo(20.0), rig.clock);
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 20.0, 1.5)));
  int flat = 0, n = 0;
  double max_lat = 0.0;
  for (; n < 1200 && !runner.arrived(); ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    const auto& tel = runner.lastTelemetry();
    flat += tel.mode == ControlMode::kFlat ? 1 : 0;
    if (n > 100) max_lat = std::max(max_lat, std::fabs(tel.errors.dy));
    rig.act(c, dt);
  }
  EXPECT_TRUE(runner.arrived());
  EXPECT_EQ(runner.lastTelemetry().stop, StopReason::kArrived);
  EXPECT_GT(flat, 0.95 * n);
  EXPECT_LT(max_lat, 0.05);
}

TEST(MissionRunner, ThePedestrianGovernorIsFittedToTheVehiclesBrakingAndServo) {
  // Both bisnavd and the scenario driver build the runner from the vehicle's limit table and the
  // identified speed servo: a vehicle that brakes at 0.4 m/s^2 behind a 0.7 s servo must not be
  // governed with the CyCab's 0.8 m/s^2 / 0.5 s stopping envelope.
  Rig rig;
  MissionRunnerOptions opt = optionsTo(20.0);
  opt.limits.a_max = 0.4;
  opt.speed_servo.tau_s = 0.7;
  MissionRunner weak(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), opt, rig.clock);
  EXPECT_EQ(weak.governorOptions().decel, 0.4);
  EXPECT_NEAR(weak.governorOptions().lag_s, 0.7 + opt.governor.sensing_lag_s, 1e-12);
  // The blind-zone guard (reversing among remembered people) likewise: braking and dead time.
  EXPECT_EQ(weak.blindZoneOptions().decel, 0.4);
  EXPECT_NEAR(weak.blindZoneOptions().lag_s, 0.7 + opt.blind_zone.command_lag_s, 1e-12);
  EXPECT_EQ(weak.governorOptions().side_max_age_s, opt.blind_zone.memory_s);
  MissionRunnerOptions cycab = optionsTo(20.0);
  cycab.speed_servo.tau_s = 0.3;
  MissionRunner c(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), cycab, rig.clock);
  EXPECT_EQ(c.governorOptions().decel, cycab.governor.decel);
  EXPECT_EQ(c.governorOptions().lag_s, cycab.governor.lag_s);
  EXPECT_EQ(c.blindZoneOptions().decel, cycab.blind_zone.decel);
  EXPECT_EQ(c.blindZoneOptions().lag_s, cycab.blind_zone.lag_s);
}

TEST(MissionRunner, StaleInputsAndNoPlanStopWithAReason) {
  Rig rig;
  const double dt = 0.05;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), optionsTo(20.0), rig.clock);
  rig.sense(0.0);
  runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
  EXPECT_EQ(runner.lastTelemetry().stop, StopReason::kNoTrajectory);
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 20.0, 1.5)));
  rig.clock.set(1.0);  // odometry from t = 0 is 1 s old
  EXPECT_EQ(runner.tick(dt, rig.odo, rig.odo_pose, nullptr).v, 0.0);
  EXPECT_EQ(runner.lastTelemetry().stop, StopReason::kStaleOdometry);
  rig.odo.stamp = 1.0;  // fresh odometry, but the last scan is 1 s old
  runner.tick(dt, rig.odo, rig.odo_pose, nullptr);
  EXPECT_EQ(runner.lastTelemetry().stop, StopReason::kStaleScan);
  EXPECT_STREQ(stopReasonName(StopReason::kStaleScan), "stale_scan");
}

TEST(MissionRunner, StopsBeforeAnObstacleAndRequestsAReplanWithoutBlocking) {
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.0), 0.0, 0.0, 0.0);
  rig.wall_x = 12.0;  // the lane is blocked
  const double dt = 0.05;
  int requests = 0;
  ReplanRequest last;
  auto opt = optionsTo(25.0);
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), opt, rig.clock,
                       [&](const ReplanRequest& r) { ++requests; last = r; });
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 25.0, 1.5)));
  double min_gap = 1e9;
  int n_req = 1200;
  for (int n = 0; n < n_req; ++n) {
    if (requests > 0 && n_req == 1200) n_req = n + 20;  // a few ticks after the request: still driving
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    rig.act(c, dt);
    const Vec2 front = rig.truth.pose() * Vec2(1.55, 0.0);
    min_gap = std::min(min_gap, rig.wall_x - front.x());
    if (std::getenv("BISNAV_DEBUG") && n % 5 == 0 && n > 250 && n < 360) {
      const auto& t = runner.lastTelemetry();
      std::printf("t=%.1f x=%.2f y=%.2f th=%.2f phi=%.2f dphi=%.2f aphi=%.2f dy=%.2f v=%.2f mode=%d des=%.2f av=%.2f tau=%.2f frz=%d d3=%.2f d4=%.2f\n", n * dt, rig.truth.x,
                  rig.truth.y, rig.truth.theta, rig.truth.phi, t.desired.phi, t.avoided.phi, t.errors.dy, rig.truth.v, static_cast<int>(t.mode), t.desired.v, t.avoided.v, t.tau, t.mode == ControlMode::kFrozen,
                  t.sectors[3], t.sectors[4]);
    }
  }
  EXPECT_GT(min_gap, 0.2);            // never touched the obstacle
  EXPECT_EQ(requests, 1);             // one request; pending until a plan comes back
  EXPECT_TRUE(runner.replanPending());
  EXPECT_NE(last.reason, ReplanReason::kNone);
  EXPECT_GT(last.sequence, 0u);
  // Hand-over: a new plan (here: the obstacle removed, the same line from the current position).
  rig.wall_x = 1e6;
  const Vec2 h = rig.m->flatPoint(rig.truth);
  auto plan = straightPlan(*rig.m, 25.0 - h.x(), 1.5);
  for (auto& s : plan.samples) {
    s.y.x() += h.x();
    s.state.x += h.x();
  }
  plan.id = 8;
  runner.offerTrajectory(std::make_shared<Trajectory>(plan));
  double prev_v = rig.truth.v, prev_a = 0.0, max_j = 0.0;
  for (int n = n_req; n < n_req + 300; ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    const double a = (c.v - prev_v) / dt;
    max_j = std::max(max_j, std::fabs(a - prev_a) / dt);
    prev_a = a;
    prev_v = c.v;
    rig.act(c, dt);
  }
  EXPECT_FALSE(runner.replanPending());
  EXPECT_EQ(runner.lastTelemetry().trajectory_id, 8u);
  EXPECT_LE(max_j, runner.options().limits.j_brake_max + 1e-6);
}

TEST(MissionRunner, HeldStillTheWheelsTakeThePlansSteering) {
  // A pedestrian-sized obstacle standing just before the bumper of the car at rest, a little left of the
  // lane: the car waits (no planner). While it is held still the steering command follows the plan's steering (here
  // straight), not the avoidance's argmax at V = 0 (a flat ridge: the wheels went to full lock and the
  // car later set off swinging its sides; citr_front, session 8).
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.0), 0.0, 0.0, 0.0);
  rig.obstacle = Vec2(2.0, 0.2);     // someone standing 0.4 m before the bumper, a little left
  const double dt = 0.05;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), optionsTo(25.0), rig.clock);
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 25.0, 1.5)));
  int held = 0, held_run = 0;  // held ticks in all, and in a row
  double worst = 0.0, worst_phi = 0.0;
  for (int n = 0; n < 600; ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    rig.act(c, dt);
    const auto& t = runner.lastTelemetry();
    if (std::getenv("BISNAV_DEBUG") && n % 20 == 0)
      std::printf("t=%.1f x=%.2f v=%.3f phi=%.2f cmd=%.2f,%.2f des=%.2f,%.2f av=%.3f stop=%d\n", n * dt, rig.truth.x, rig.truth.v, rig.truth.phi, c.v, c.phi,
                  t.desired.v, t.desired.phi, t.avoided.v, static_cast<int>(t.stop));
    if (t.avoided.v == 0.0 && std::fabs(rig.truth.v) < 1e-3) {
      ++held;
      if (++held_run > 20) {  // 1 s into this wait (the steering rate limit brings the wheels over)
        worst = std::max(worst, std::fabs(c.phi - t.desired.phi));
        worst_phi = std::max(worst_phi, std::fabs(c.phi));
      }
    } else {
      held_run = 0;
    }
  }
  ASSERT_GT(held, 100) << "the car waits in front of the obstacle";
  std::printf("held %d ticks: |phi command - plan| max %.3f rad, |phi| max %.3f rad\n", held, worst, worst_phi);
  EXPECT_LT(worst, 0.02) << "steering command vs the plan's while held";
  EXPECT_LT(worst_phi, 0.1);
}

TEST(MissionRunner, AReplanWhileDrivingHandsOverWithoutSlowingDown) {
  // Issue 6 Deliver 5 "switch over without a jerk": a replan asked at speed carries the car's speed (the
  // planner's profile starts at it, speed_profile.hpp v_start) and the new plan, which starts at the
  // pose of the request, takes over at the sample nearest to the car when it arrives later, so the car
  // keeps its speed. (Before: the request said v = 0, the hand-over restarted the plan at tau = 0 behind
  // the car: the car braked to the plan's standstill start and accelerated again.)
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.0), 0.0, 0.0, 0.0);
  const double dt = 0.05;
  int requests = 0;
  ReplanRequest last;
  auto opt = optionsTo(20.0);
  opt.replan.deviation_max = 0.3;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), opt, rig.clock,
                       [&](const ReplanRequest& r) { ++requests; last = r; });
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 20.0, 1.5)));
  int n = 0;
  for (; n < 400 && requests == 0; ++n) {
    if (n == 200) rig.truth.y += 0.4;  // cruising: the car is pushed off the path (deviation > 0.3 m)
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    rig.act(runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan), dt);
  }
  ASSERT_EQ(requests, 1);
  ASSERT_GT(rig.truth.v, 1.0);
  EXPECT_NEAR(last.from.v, rig.truth.v, 0.1);  // the request carries the speed
  // The new plan from the pose of the request at its speed v0 (cruise along y = y0), offered 0.5 s later.
  const double v0 = last.from.v, x0 = rig.m->flatPoint(last.from).x(), y0 = rig.m->flatPoint(last.from).y();
  test::FlatLaw law{[=](double t) { return Vec2(x0 + v0 * t, y0); }, [=](double) { return Vec2(v0, 0.0); },
                    [=](double) { return Vec2(0.0, 0.0); }, [=](double) { return Vec2(0.0, 0.0); }, 1};
  auto plan = test::sampleTrajectory(*rig.m, law, 20.0, dt);
  for (auto& smp : plan.samples) smp.state.theta = 0.0;
  plan.id = 9;
  ASSERT_NEAR(plan.samples.front().state.v, v0, 1e-6);
  for (int k = 0; k < 10; ++k, ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    rig.act(runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan), dt);
  }
  runner.offerTrajectory(std::make_shared<Trajectory>(plan));
  double min_v = 1e9;
  for (int k = 0; k < 60; ++k, ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    if (k == 0) {
      EXPECT_EQ(runner.lastTelemetry().trajectory_id, 9u);
      EXPECT_GT(runner.lastTelemetry().tau, 0.3);  // taken over where the car is, not at the plan's start
    }
    min_v = std::min(min_v, c.v);
    rig.act(c, dt);
  }
  EXPECT_GT(min_v, 0.9 * v0);
}

// A pedestrian walking slowly ahead of the car in a lane too narrow to pass him (unmapped walls 0.6 m
// beside the car, as a crowd's people beside it): the §3 avoidance alone scales V_d by sig(D) of every
// near sector below the stop band and the car stands still behind him (the dense-crowd deadlock: with
// the walls 1.4 m away it follows him without the creep); with the crowd creep (crowd_creep.hpp) it
// follows him at the creep speed, held off by the pedestrian governor / the swept footprint.
struct FollowResult {
  double travelled = 0.0, min_gap = 1e9;
  double max_front_x = -1e9;      // m, the front bumper's furthest x (map frame)
  double creep_side_speed = 0.0;  // m/s, largest sideways speed of a bumper while creeping
  bool crept = false;
};
struct FollowSetup {
  double y0 = 0.0, theta0 = 0.0;  // the car's start beside / off the plan
  double side_closing_max = CreepOptions{}.side_closing_max;
  // A 0.3 m deep obstacle across the lane at x = stored_box_x in the STORED map only (the laser does not
  // see it: a parked car where the front laser does not look).
  double stored_box_x = 1e6;
  bool prediction = true;  // MissionRunner::setPrediction (the creep needs the governor's observed motion)
};
FollowResult followAWalker(bool creep, double walk_speed, double side_y, const FollowSetup& setup = {}) {
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, setup.y0), setup.theta0, 0.0, 0.0);
  rig.side_y = side_y;
  const double dt = 0.05;
  auto opt = optionsTo(40.0);
  opt.creep.enabled = creep;
  opt.creep.side_closing_max = setup.side_closing_max;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), opt, rig.clock);
  runner.setPrediction(setup.prediction);
  // An empty static map (the creep and the side check need it: tracks are then unmapped returns only).
  const OccupancyGrid empty = gridWhere(Vec2(-10.0, -10.0), 0.1, 800, 200, [&](const Vec2& p) {
    return p.x() >= setup.stored_box_x && p.x() <= setup.stored_box_x + 0.3 && std::fabs(p.y()) <= 0.8;
  });
  runner.setStaticMap(std::make_shared<const DistanceField>(buildDistanceField(empty)));
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 40.0, 1.5)));
  FollowResult r;
  const double x0 = rig.truth.x;
  for (int n = 0; n < 600; ++n) {
    const double t = n * dt;
    rig.obstacle = Vec2(4.5 + walk_speed * t, 0.0);  // disc of radius 0.3 m
    rig.clock.set(t);
    rig.sense(t);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    rig.act(c, dt);
    r.crept = r.crept || runner.lastTelemetry().creep;
    if (runner.lastTelemetry().creep) {
      // Sideways speed of the footprint's far bumper about the ICR (the unseen sides / rear), m/s.
      const double phi = std::max(std::fabs(rig.truth.phi), std::fabs(c.phi));
      if (phi > 1e-4) {
        const Vec2 icr = rig.m->icr(phi);
        const double kappa = 1.0 / std::hypot(rig.m->wheelbase() - icr.x(), icr.y());
        r.creep_side_speed = std::max(r.creep_side_speed, std::fabs(c.v) * kappa * std::max(std::fabs(-0.35 - icr.x()), std::fabs(1.55 - icr.x())));
      }
    }
    const Vec2 p = rig.truth.pose().inverse() * rig.obstacle;  // R frame
    const double dx = std::max({0.0, p.x() - 1.55, -0.35 - p.x()}), dy = std::max(0.0, std::fabs(p.y()) - 0.6);
    r.min_gap = std::min(r.min_gap, std::hypot(dx, dy) - 0.3);
    r.max_front_x = std::max(r.max_front_x, (rig.truth.pose() * Vec2(1.55, 0.0)).x());
  }
  r.travelled = rig.truth.x - x0;
  return r;
}

TEST(MissionRunner, FollowsASlowPedestrianItCannotPassInsteadOfStandingBehindHim) {
  const FollowResult without = followAWalker(false, 0.25, 1.2);
  const FollowResult with = followAWalker(true, 0.25, 1.2);
  std::printf("without: travelled %.2f m, min gap %.2f m; with creep: travelled %.2f m, min gap %.2f m\n",
              without.travelled, without.min_gap, with.travelled, with.min_gap);
  EXPECT_FALSE(without.crept);
  EXPECT_TRUE(with.crept);
  EXPECT_GT(with.travelled, without.travelled + 2.0);
  EXPECT_GT(with.min_gap, 0.3);
}

// Without the observed motion (prediction off: the governor predicts every pedestrian standing) the
// creep does not act: the governor is one of its safety conditions, and one that ignores walking people
// does not stop it for someone walking towards the car (session 15: uni_examples with prediction off,
// 18 at-fault contacts with the creep, 11 without).
TEST(MissionRunner, TheCreepNeedsTheObservedMotion) {
  const FollowResult without = followAWalker(false, 0.25, 1.2, {.prediction = false});
  const FollowResult r = followAWalker(true, 0.25, 1.2, {.prediction = false});
  std::printf("prediction off: creep enabled travelled %.2f m, disabled %.2f m\n", r.travelled, without.travelled);
  EXPECT_FALSE(r.crept);
  EXPECT_NEAR(r.travelled, without.travelled, 1e-9);
}

// The creep's sweep checks the stored map's obstacle edges too (MissionRunner::appendStaticEdges): an
// obstacle of the stored map the laser does not see stops the creep before it. Without that check the
// car crept through it (measured: its front bumper reached x = 8.7 m).
TEST(MissionRunner, TheCreepStopsBeforeAStoredObstacleTheLaserDoesNotSee) {
  const double box_x = 3.5;  // between the car (front bumper at 1.55 m) and the walker (from 4.5 m)
  const FollowResult r = followAWalker(true, 0.25, 1.2, {.stored_box_x = box_x});
  std::printf("creep with a stored obstacle at x = %.1f m: travelled %.2f m, front bumper reached x = %.2f m\n", box_x,
              r.travelled, r.max_front_x);
  EXPECT_TRUE(r.crept);
  EXPECT_GT(r.travelled, 1.0);
  EXPECT_LT(r.max_front_x, box_x);
}

// The same walker, the car starting 0.4 m beside the plan and 0.25 rad off its heading: the law steers
// hard back onto the plan while the avoidance holds the car, and the creep moved it with that steering
// (the sides and rear, out of the laser's field, swinging sideways at > 0.05 m/s: students001's creep
// side contacts). The creep must keep the sideways speed of the unseen footprint at side_closing_max.
TEST(MissionRunner, CreepKeepsTheUnseenSidesFromSwingingIntoPeople) {
  const FollowResult r = followAWalker(true, 0.25, 1.2, {.y0 = 0.4, .theta0 = -0.25});
  // The behaviour before condition 4 (no bound): the test's situation does swing the sides.
  const FollowResult old = followAWalker(true, 0.25, 1.2, {.y0 = 0.4, .theta0 = -0.25, .side_closing_max = 1e9});
  std::printf("creeping with a turn: travelled %.2f m, min gap %.2f m, side speed max %.3f m/s (unbounded: %.2f m, %.3f m/s)\n",
              r.travelled, r.min_gap, r.creep_side_speed, old.travelled, old.creep_side_speed);
  EXPECT_GT(old.creep_side_speed, 0.05);
  EXPECT_TRUE(r.crept);
  EXPECT_GT(r.travelled, 2.0);
  EXPECT_LE(r.creep_side_speed, CreepOptions{}.side_closing_max + 1e-6);
}

// Reversing 10 m at 1 m/s on an empty stored map while a pedestrian walks slowly away 3 m in front of the
// car (tracked, so nobody is "out of view" and the seen-free gate does not hold): among people the car
// backs up no faster than crowd_reverse_speed (blind_zone_guard.hpp), since whoever is behind it need
// not have been seen (session 16: a milling crowd, reverses at 0.7 m/s caught up with people walking
// away), unless a second laser watches behind it.
// Returns the largest reverse speed between 2 s (the track confirmed) and 5.5 s (he is 6 m away at ~5.9 s).
double reverseAwayFromAWalker(bool walker, double crowd_reverse_speed, bool rear_laser = false) {
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.0), 0.0, 0.0, 0.0);
  const double dt = 0.05;
  auto opt = optionsTo(-10.0);
  opt.blind_zone.crowd_reverse_speed = crowd_reverse_speed;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), opt, rig.clock);
  const OccupancyGrid empty = gridWhere(Vec2(-20.0, -10.0), 0.1, 400, 200, [](const Vec2&) { return false; });
  runner.setStaticMap(std::make_shared<const DistanceField>(buildDistanceField(empty)));
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 10.0, 1.0, -1)));
  double v_max = 0.0;
  for (int n = 0; n < 120; ++n) {
    const double t = n * dt;
    if (walker) rig.obstacle = Vec2(3.0 + 0.25 * t, 0.0);
    rig.clock.set(t);
    rig.sense(t);
    if (rear_laser) {  // a second laser on the rear bumper, facing back, nothing in its field
      LaserScan rear = rig.scan;
      rear.vehicle_from_laser = Pose2{-0.35, 0.0, M_PI};
      std::fill(rear.ranges.begin(), rear.ranges.end(), std::nanf(""));
      runner.observeAuxScan(rear);
    }
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan);
    rig.act(c, dt);
    if (t >= 2.0 && t <= 5.5) v_max = std::max(v_max, -rig.truth.v);
  }
  return v_max;
}

TEST(MissionRunner, AmongPeopleTheBlindReverseIsSlow) {
  const double alone = reverseAwayFromAWalker(false, BlindZoneOptions{}.crowd_reverse_speed);
  const double among = reverseAwayFromAWalker(true, BlindZoneOptions{}.crowd_reverse_speed);
  const double uncapped = reverseAwayFromAWalker(true, 0.0);
  const double watched = reverseAwayFromAWalker(true, BlindZoneOptions{}.crowd_reverse_speed, true);
  std::printf("reverse speed max: alone %.2f m/s, walker in front %.2f m/s (cap off: %.2f m/s; a rear laser: %.2f m/s)\n",
              alone, among, uncapped, watched);
  EXPECT_GT(alone, 0.6);     // nobody near: the plan's speed (0.69 m/s by 5.5 s)
  EXPECT_GT(uncapped, 0.6);  // the cap is what slows it
  EXPECT_GT(watched, 0.6);   // not blind behind: no cap
  EXPECT_LE(among, BlindZoneOptions{}.crowd_reverse_speed + 1e-6);
  EXPECT_GT(among, 0.2);     // slow, not stopped
}

// Reversing 10 m at 1 m/s towards a pedestrian standing 4 m behind the rear bumper, whom the front laser
// cannot see; optionally with a second laser on the rear bumper (270 deg facing back, a scan every 0.1 s).
// Returns the smallest gap between his disc and the rear bumper, and the car's speed at the end.
std::pair<double, double> reverseTowardsAPedestrian(bool rear_laser) {
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.0), 0.0, 0.0, 0.0);
  const Vec2 ped(-4.95, 0.0);  // rear bumper at x = -0.95
  LaserScan rear;
  rear.vehicle_from_laser = Pose2{-0.35, 0.0, M_PI};
  rear.angle_min = -0.75 * M_PI;
  rear.angle_increment = M_PI / 180;
  rear.ranges.assign(271, std::nanf(""));
  const double dt = 0.05;
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), optionsTo(-10.0), rig.clock);
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 10.0, 1.0, -1)));
  double min_gap = 1e9;
  for (int n = 0; n < 500 && !runner.arrived(); ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    if (rear_laser && n % 2 == 0) {
      rear.stamp = n * dt;
      const Vec2 p = (rig.truth.pose() * rear.vehicle_from_laser).inverse() * ped;
      for (std::size_t i = 0; i < rear.ranges.size(); ++i) {
        const Vec2 u(std::cos(rear.angle(i)), std::sin(rear.angle(i)));
        const double b = u.dot(p), disc = b * b - (p.squaredNorm() - 0.09);
        rear.ranges[i] = (disc >= 0 && b > 0) ? static_cast<float>(b - std::sqrt(disc)) : std::nanf("");
      }
      runner.observeAuxScan(rear);
    }
    rig.act(runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan), dt);
    min_gap = std::min(min_gap, (rig.truth.pose() * Vec2(-0.35, 0.0)).x() - ped.x() - 0.3);
  }
  return {min_gap, rig.truth.v};
}

TEST(MissionRunner, ASecondLaserBehindStopsTheReverseBeforeAPedestrianTheFrontOneCannotSee) {
  const auto [blind_gap, blind_v] = reverseTowardsAPedestrian(false);
  EXPECT_LT(blind_gap, 0.0);  // one front laser: reverses into him
  const auto [gap, v] = reverseTowardsAPedestrian(true);
  EXPECT_GT(gap, 0.2);  // tracked from behind: the reverse cap stops the car before him
  EXPECT_LT(std::fabs(v), 0.05);
}

TEST(MissionRunner, TheReverseSweepFollowsTheArcWhereTheRearRaysLookStraightBack) {
  // A parked car's corner 0.15 m out from the left side of the rear overhang (footprint x -0.35..1.55,
  // |y| <= 0.6): straight back it is never in the way, reversing with the wheels turned left the rear
  // swings left into it (the rear axle counter-steers).
  Rig rig;
  const OccupancyGrid g = gridWhere(Vec2(-10.0, -10.0), 0.05, 400, 400, [](const Vec2& p) {
    return p.x() >= -3.0 && p.x() <= -0.5 && p.y() >= 0.75 && p.y() <= 2.5;
  });
  const DistanceField f = buildDistanceField(g);
  const std::vector<Vec2> outline = footprintOutline(rig.m->params().footprint, 0.2);
  ASSERT_GE(outline.size(), 4u);
  for (std::size_t i = 1; i < outline.size(); ++i) EXPECT_LE((outline[i] - outline[i - 1]).norm(), 0.2 + 1e-9);
  const VehicleState car{0.0, 0.0, 0.0, 0.0, 0.0};
  const FootprintBox box = FootprintBox::of(rig.m->params().footprint);
  BlindZoneGuard guard(BlindZoneOptions{}, box.x_min, box.half_width);
  EXPECT_EQ(guard.rearStaticClearance(car.pose(), f), BlindZoneGuard::kFree);  // the rays pass beside it
  const double hit = guard.options().static_hit_m;
  EXPECT_TRUE(std::isinf(sweptStaticClearance(*rig.m, car, 0.0, -1, outline, f, hit, 4.0)));
  EXPECT_TRUE(std::isinf(sweptStaticClearance(*rig.m, car, -0.35, -1, outline, f, hit, 4.0)));  // swings right
  const double left = sweptStaticClearance(*rig.m, car, 0.35, -1, outline, f, hit, 4.0);
  EXPECT_GT(left, 0.05);
  EXPECT_LT(left, 1.5);
  // Where it stops, the outline is within hit_m of the obstacle; a little before, clear of it.
  const auto gap = [&](double s) {
    const VehicleState q = rig.m->step(VehicleState{0.0, 0.0, 0.0, 0.35, 0.0}, -1.0, 0.0, s);
    double d = 1e9;
    for (const Vec2& b : outline) d = std::min(d, f.at(q.pose() * b));
    return d;
  };
  EXPECT_LT(gap(left), hit + 0.03);
  EXPECT_GT(gap(std::max(0.0, left - 0.1)), hit);
  // Forward the same arc moves the rear away.
  EXPECT_TRUE(std::isinf(sweptStaticClearance(*rig.m, car, 0.35, 1, outline, f, hit, 4.0)));
}

TEST(MissionRunner, AReverseSweepLeavesTheMappedCellsTheNoseStartsIn) {
  // A wall across the way whose mapped cells reach 0.02 m past the front bumper (x 1.55): the estimate a
  // few cm into a parked car's cells, the car nose-in at it. Backing out moves the nose away: the sweep
  // is free; driving on goes deeper: 0. Before session 16 every outline point within hit_m at the start
  // ended the sweep at 0 in both directions, and the car held (uni_examples seed 16).
  Rig rig;
  OccupancyGrid g = gridWhere(Vec2(-10.0, -10.0), 0.05, 400, 400, [](const Vec2& p) { return p.x() >= 1.53; });
  const DistanceField f = buildDistanceField(g);
  const std::vector<Vec2> outline = footprintOutline(rig.m->params().footprint, 0.2);
  const VehicleState car{0.0, 0.0, 0.0, 0.0, 0.0};
  const double hit = BlindZoneOptions{}.static_hit_m;
  EXPECT_TRUE(std::isinf(sweptStaticClearance(*rig.m, car, 0.0, -1, outline, f, hit, 4.0)));
  EXPECT_TRUE(std::isinf(sweptStaticClearance(*rig.m, car, 0.3, -1, outline, f, hit, 4.0)));  // backing out turning
  EXPECT_LE(sweptStaticClearance(*rig.m, car, 0.0, 1, outline, f, hit, 4.0), hit + 1e-9);  // deeper within one check step
  // A second wall 1.0 m behind the rear bumper still ends the reverse sweep there.
  markWhere(g, [](const Vec2& p) { return p.x() <= -1.35; });
  const DistanceField f2 = buildDistanceField(g);
  const double back = sweptStaticClearance(*rig.m, car, 0.0, -1, outline, f2, hit, 4.0);
  EXPECT_GT(back, 0.8);
  EXPECT_LT(back, 1.0);
}

TEST(MissionRunner, NoHeapAllocationInTheTickAfterStartUp) {
  Rig rig;
  rig.truth = test::stateAtFlat(*rig.m, Vec2(0.0, 0.1), 0.0, 0.0, 0.0);
  rig.obstacle = Vec2(8.0, 1.2);
  const double dt = 0.05;
  int requests = 0;
  auto opt = optionsTo(30.0);
  opt.replan.blocked_timeout_s = 0.5;  // make the replan path run too
  MissionRunner runner(rig.m, std::make_unique<OdometryLocaliser>(Pose2{}), opt, rig.clock,
                       [&](const ReplanRequest&) { ++requests; });
  runner.offerTrajectory(std::make_shared<Trajectory>(straightPlan(*rig.m, 30.0, 1.5)));
  runner.requestDistribution(true);
  LaserScan rear = rig.scan;  // a second laser's scans (observeAuxScan) are counted too
  rear.vehicle_from_laser = Pose2{-0.35, 0.0, M_PI};
  for (int n = 0; n < 40; ++n) {  // start-up
    rig.clock.set(n * dt);
    rig.sense(n * dt);
    rear.stamp = n * dt;
    rear.ranges = rig.scan.ranges;  // the front's returns seen from the rear mount: clusters to track
    runner.observeAuxScan(rear);
    rig.act(runner.tick(dt, rig.odo, rig.odo_pose, &rig.scan), dt);
  }
  g_allocs = 0;
  for (int n = 40; n < 600; ++n) {
    rig.clock.set(n * dt);
    rig.sense(n * dt);  // outside the counted region below
    rear.stamp = n * dt;
    rear.ranges = rig.scan.ranges;
    g_count = true;
    if (n % 2 == 0) runner.observeAuxScan(rear);
    const Command c = runner.tick(dt, rig.odo, rig.odo_pose, (n % 2) ? &rig.scan : nullptr);
    const TickTelemetry tel = runner.latestTelemetry();
    g_count = false;
    ASSERT_TRUE(std::isfinite(tel.applied.v));
    rig.act(c, dt);
  }
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_TRUE(runner.lastTelemetry().has_distribution);
  EXPECT_GT(runner.lastTelemetry().tick, 500u);
}

}  // namespace
}  // namespace bisnav
