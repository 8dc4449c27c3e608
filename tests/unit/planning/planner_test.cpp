// Planner on small synthetic maps (issue 5 tests): corridor, U-turn with a cusp, parallel parking,
// speed-profile limits at every sample, determinism for a seed, bad input.
#include "navigation/planning/planner.hpp"

#include <gtest/gtest.h>

#include "tests/unit/planning/test_maps.hpp"
#include "tests/unit/test_vehicle.hpp"

namespace bisnav {
namespace {

// Limits of the speed profile, checked at every sample of the trajectory.
void expectLimits(const Trajectory& tr, const VehicleModel& model) {
  const VehicleLimits& l = model.params().limits;
  ASSERT_GE(tr.samples.size(), 2u);
  EXPECT_NEAR(tr.samples.front().dy.norm(), 0.0, 1e-6);
  EXPECT_NEAR(tr.samples.back().dy.norm(), 0.0, 1e-6);
  for (std::size_t i = 0; i < tr.samples.size(); ++i) {
    const TrajectorySample& s = tr.samples[i];
    const Vec2 T(std::cos(s.tau), std::sin(s.tau));
    const double v = s.dy.norm(), a = s.ddy.dot(T);
    const double vmax = s.direction > 0 ? l.v_max : l.v_reverse_max;
    EXPECT_LE(std::abs(s.state.v), vmax * 1.02) << i;
    EXPECT_LE(std::abs(a), l.a_max * 1.001) << i;
    EXPECT_LE(v * v * std::abs(s.kappa), l.a_lat_max * 1.01) << i;
    EXPECT_LE(std::abs(s.phi_dot), l.phi_rate_max * 1.01) << i;
    EXPECT_LE(std::abs(s.kappa), model.kappaMax() + 1e-9) << i;
    // jerk: d a / dt between samples
    if (i > 0) {
      const TrajectorySample& p = tr.samples[i - 1];
      const double ap = p.ddy.dot(Vec2(std::cos(p.tau), std::sin(p.tau)));
      const double ddt = s.t - p.t;
      if (ddt > 1e-6 && p.direction == s.direction) {
        EXPECT_LE(std::abs(a - ap) / ddt, l.j_max * 1.05) << i;
      }
      EXPECT_GE(s.s, p.s - 1e-9);
      EXPECT_GT(s.t, p.t);
      if (p.direction != s.direction) {  // v = 0 at a cusp (within one sample of braking)
        EXPECT_LT(v, l.a_max * tr.dt) << i;
      }
      // kappa continuous (curvature-continuous path): bounded change per sample
      EXPECT_LT(std::abs(s.kappa - p.kappa), 0.2) << i;
    }
    // Flat output consistent with the state: H computed from the state equals y.
    EXPECT_LT((model.flatPoint(s.state) - s.y).norm(), 1e-6) << i;
  }
}

struct Fixture {
  OccupancyGrid grid;
  std::shared_ptr<const VehicleModel> model = test::cycab();
  std::unique_ptr<Planner> planner;
  void make(PlannerOptions o = {}) { planner = std::make_unique<Planner>(model, test::field(grid), o); }
};

TEST(Planner, Corridor) {
  Fixture f;
  f.grid = test::freeGrid(30, 8);
  test::box(f.grid, 0, 0, 30, 1.0);
  test::box(f.grid, 0, 7.0, 30, 8);
  test::box(f.grid, 12, 1.0, 14, 4.0);  // a pillar to drive around
  f.make();
  PlanRequest rq;
  rq.start = {2.5, 3.0, 0.0, 0.0, 0.0};
  rq.goal = {27.0, 3.0, 0.0};
  rq.budget_s = 3.0;
  const PlanResult r = f.planner->plan(rq);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  EXPECT_LT(r.max_curvature_jump, 1e-9);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_GT(r.length_m, 24.0);
  const auto& tr = r.trajectory;
  EXPECT_NEAR(tr.samples.front().state.x, 2.5, 1e-6);
  EXPECT_NEAR(tr.samples.back().state.x, 27.0, 1e-6);
  EXPECT_NEAR(tr.samples.back().state.y, 3.0, 1e-6);
  EXPECT_NEAR(angleDiff(tr.samples.back().state.theta, 0.0), 0.0, 1e-6);
  expectLimits(tr, *f.model);
  // Every sample is collision-free.
  for (const auto& s : tr.samples) EXPECT_GE(f.planner->checker().clearance(s.state.pose()), -1e-9);
}

// A U-turn in a 4.6 m corridor closed at one end (turning radius 1.7 m): needs a cusp.
TEST(Planner, UTurnNeedsCusp) {
  Fixture f;
  f.grid = test::freeGrid(14, 5.6);
  test::box(f.grid, 0, 0, 14, 0.5);
  test::box(f.grid, 0, 5.1, 14, 5.6);
  test::box(f.grid, 13.5, 0, 14, 5.6);
  f.make();
  PlanRequest rq;
  rq.start = {6.0, 2.8, 0.0, 0.0, 0.0};
  rq.goal = {6.0, 2.8, kPi};
  rq.budget_s = 5.0;
  const PlanResult r = f.planner->plan(rq);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  EXPECT_GE(r.cusps, 1);
  EXPECT_EQ(r.trajectory.cusps, r.cusps);
  EXPECT_LT(r.max_curvature_jump, 1e-9);
  expectLimits(r.trajectory, *f.model);
  bool reverse = false;
  for (const auto& s : r.trajectory.samples) reverse |= s.direction < 0;
  EXPECT_TRUE(reverse);
}

// Forward-only (the replan among people, replan_planner.hpp forward_first): two 7.5 m lanes joined by a
// 5.5 m aisle at each end around an 8 m island (a car-park row). The car heads east in the south lane,
// the goal heads west in the north lane near the west end: the holonomic distance leads west, where a
// forward-only car would first have to turn round, and the RS distance (which may reverse) is short.
// Forward ways: turn round in the south lane and take the west aisle (then turn round again), or go east
// round the island (~75 m). With the RS word as
// heuristic and steering method the search found no path in the default 20000 expansions (the RS length
// is short where a forward car must still turn round, and the shortest RS word to the goal mostly reverses,
// so no goal connection is tried); with the Dubins word it finds one.
TEST(Planner, ForwardOnlyGoesRoundTheRowToAGoalBehind) {
  Fixture f;
  f.grid = test::freeGrid(50, 24, 0.1);
  test::box(f.grid, 0, 0, 50, 0.5);
  test::box(f.grid, 0, 23.5, 50, 24);
  test::box(f.grid, 0, 0, 0.5, 24);
  test::box(f.grid, 49.5, 0, 50, 24);
  test::box(f.grid, 6, 8, 44, 16);  // the island
  PlannerOptions o;
  o.allow_reverse = false;
  o.safety_margin_m = 0.15;
  o.search_iterations = 20000;  // the planner's default
  f.make(o);
  PlanRequest rq;
  rq.start = {10.0, 4.25, 0.0, 0.0, 0.0};
  rq.goal = {14.0, 19.75, kPi};
  rq.budget_s = 30.0;
  const PlanResult r = f.planner->plan(rq);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  EXPECT_EQ(r.cusps, 0);
  for (const auto& s : r.trajectory.samples) {
    EXPECT_GT(s.direction, 0);
    EXPECT_GE(f.planner->checker().clearance(s.state.pose()), 0.15 - 1e-6);
  }
  EXPECT_NEAR(r.trajectory.samples.back().state.x, 14.0, 1e-6);
  EXPECT_NEAR(angleDiff(r.trajectory.samples.back().state.theta, kPi), 0.0, 1e-6);
  expectLimits(r.trajectory, *f.model);
}

// Parallel parking between two parked cars: a gap of 2.2 car lengths (4.2 m for the 1.9 m CyCab),
// 0.2 m from the kerb.
TEST(Planner, ParallelParking) {
  Fixture f;
  f.grid = test::freeGrid(20, 8);
  test::box(f.grid, 0, 0, 20, 0.3);    // kerb
  test::box(f.grid, 4.0, 0.3, 7.0, 1.6);   // parked car behind
  test::box(f.grid, 11.2, 0.3, 14.2, 1.6); // parked car ahead: gap 4.2 m for a 1.9 m car
  f.make();
  PlanRequest rq;
  rq.start = {3.0, 4.0, 0.0, 0.0, 0.0};
  rq.goal = {8.55, 1.1, 0.0};  // R; the body spans 8.2 .. 10.1 x 0.5 .. 1.7
  rq.budget_s = 5.0;
  const PlanResult r = f.planner->plan(rq);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  EXPECT_LT(r.max_curvature_jump, 1e-9);
  expectLimits(r.trajectory, *f.model);
  EXPECT_NEAR(r.trajectory.samples.back().state.x, 8.55, 1e-6);
  EXPECT_NEAR(r.trajectory.samples.back().state.y, 1.1, 1e-6);
  for (const auto& s : r.trajectory.samples) EXPECT_GE(f.planner->checker().clearance(s.state.pose()), -1e-9);
}

// Same seed -> the same path (the search is budgeted by expansion counts, not time).
TEST(Planner, DeterministicForSeed) {
  Fixture f;
  f.grid = test::freeGrid(20, 20);
  test::box(f.grid, 6, 0, 8, 14);
  test::box(f.grid, 12, 6, 14, 20);
  f.make();
  PlanRequest rq;
  rq.start = {3, 3, kPi / 2, 0, 0};
  rq.goal = {17, 17, kPi / 2};
  rq.budget_s = 5.0;
  rq.seed = 11;
  const PlanResult a = f.planner->plan(rq), b = f.planner->plan(rq);
  ASSERT_EQ(a.status, PlanStatus::kExact) << a.message;
  ASSERT_EQ(b.status, PlanStatus::kExact);
  ASSERT_EQ(a.trajectory.samples.size(), b.trajectory.samples.size());
  for (std::size_t i = 0; i < a.trajectory.samples.size(); ++i)
    ASSERT_EQ(a.trajectory.samples[i].y, b.trajectory.samples[i].y);
  EXPECT_NE(a.trajectory.id, b.trajectory.id);
}

// "Search again" (paper §2.5): another seed perturbs the search's edge costs -> another path.
TEST(Planner, SearchAgainDiffers) {
  Fixture f;
  f.grid = test::freeGrid(20, 20);
  test::box(f.grid, 6, 0, 8, 14);
  test::box(f.grid, 12, 6, 14, 20);
  f.make();
  PlanRequest rq;
  rq.start = {3, 3, kPi / 2, 0, 0};
  rq.goal = {17, 17, kPi / 2};
  rq.budget_s = 5.0;
  rq.seed = 11;
  const PlanResult a = f.planner->plan(rq);
  ASSERT_EQ(a.status, PlanStatus::kExact) << a.message;
  rq.seed = 12;
  const PlanResult c = f.planner->plan(rq);
  ASSERT_EQ(c.status, PlanStatus::kExact) << c.message;
  EXPECT_NE(c.length_m, a.length_m);
}

TEST(Planner, BadInput) {
  Fixture f;
  f.grid = test::freeGrid(20, 10);
  test::box(f.grid, 9, 0, 10, 10);  // wall: right half unreachable
  f.make();
  PlanRequest rq;
  rq.start = {3, 5, 0, 0, 0};
  rq.goal = {6, 5, 0};
  rq.budget_s = 0.5;
  auto plan = [&](auto mutate) { PlanRequest q = rq; mutate(q); return f.planner->plan(q); };
  auto nan = std::nan("");
  EXPECT_EQ(plan([&](PlanRequest& q) { q.start.x = nan; }).status, PlanStatus::kInvalidStart);
  EXPECT_EQ(plan([&](PlanRequest& q) { q.goal.theta = nan; }).status, PlanStatus::kInvalidGoal);
  const PlanResult out = plan([](PlanRequest& q) { q.goal.x = 40; });
  EXPECT_EQ(out.status, PlanStatus::kInvalidGoal);
  EXPECT_NE(out.message.find("outside the map"), std::string::npos) << out.message;
  const PlanResult col = plan([](PlanRequest& q) { q.start.x = 9.2; });
  EXPECT_EQ(col.status, PlanStatus::kInvalidStart);
  EXPECT_NE(col.message.find("clearance"), std::string::npos) << col.message;
  EXPECT_LT(col.min_clearance_m, 0.0);
  EXPECT_EQ(plan([](PlanRequest& q) { q.goal = {0.2, 5, 0}; }).status, PlanStatus::kInvalidGoal);  // rear overhang outside the map
  const PlanResult unreachable = plan([](PlanRequest& q) { q.goal = {15, 5, 0}; });
  EXPECT_EQ(unreachable.status, PlanStatus::kNoPath) << unreachable.message;
  EXPECT_LT(unreachable.time_ms, 500.0);
  std::atomic<bool> cancel{true};
  const PlanResult cc = plan([&](PlanRequest& q) { q.goal = {6, 5, kPi}; q.cancel = &cancel; });
  EXPECT_EQ(cc.status, PlanStatus::kCancelled) << cc.message;
  // Empty map.
  Planner empty(f.model, std::make_shared<const DistanceField>(), {});
  const PlanResult e = empty.plan(rq);
  EXPECT_EQ(e.status, PlanStatus::kInvalidStart);
  EXPECT_NE(e.message.find("0x0"), std::string::npos);
  EXPECT_EQ(planStatusName(PlanStatus::kTimeout), "TIMEOUT");
}

// Start = goal: EXACT with one standstill sample (not a speed-profile error).
TEST(Planner, AlreadyAtGoal) {
  Fixture f;
  f.grid = test::freeGrid(10, 10);
  f.make();
  PlanRequest rq;
  rq.start = {5.0, 5.0, 0.3, 0.0, 0.0};
  rq.goal = {5.0, 5.0, 0.3};
  const PlanResult r = f.planner->plan(rq);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  ASSERT_EQ(r.trajectory.samples.size(), 1u);
  EXPECT_EQ(r.trajectory.samples[0].state.v, 0.0);
  EXPECT_NEAR(r.trajectory.samples[0].state.x, 5.0, 1e-9);
  EXPECT_EQ(r.length_m, 0.0);
}

TEST(Planner, TimeoutWithinBudget) {
  Fixture f;
  // A narrow slot the car cannot turn into: connected for the disc test, infeasible in practice.
  f.grid = test::freeGrid(12, 12);
  test::box(f.grid, 0, 0, 12, 0.3);
  test::box(f.grid, 0, 11.7, 12, 12);
  test::box(f.grid, 0, 0, 0.3, 12);
  test::box(f.grid, 11.7, 0, 12, 12);
  test::box(f.grid, 0.3, 6.0, 10.5, 6.6);  // wall with a 1.2 m gap at the right end
  f.make();
  PlanRequest rq;
  rq.start = {2, 3, 0, 0, 0};
  rq.goal = {2, 9, 0};
  rq.budget_s = 0.3;
  const PlanResult r = f.planner->plan(rq);
  EXPECT_TRUE(r.status == PlanStatus::kTimeout || r.status == PlanStatus::kNoPath) << planStatusName(r.status);
  EXPECT_LT(r.time_ms, 300.0 + 250.0);
}

TEST(Planner, NoSteeringVehicle) {
  VehicleParams p = cycabDefaults();
  p.limits.phi_max = 0.0;
  auto m = VehicleModel::create(p);
  if (!m.ok()) {
    EXPECT_NE(m.error().message.find("phi_max"), std::string::npos) << m.error().message;
    return;
  }
  OccupancyGrid g = test::freeGrid(10, 10);
  Planner pl(m.value(), test::field(g), {});
  PlanRequest rq;
  rq.start = {3, 5, 0, 0, 0};
  rq.goal = {6, 5, 1.0};
  EXPECT_EQ(pl.plan(rq).status, PlanStatus::kNoPath);
}

}  // namespace
}  // namespace bisnav
