// planReplan (server/runtime/replan_planner.hpp): the replan policy shared by bisnavd and the
// scenario runner's autonomous driver - people margin fallback, the footprint kept clear, the
// reverse policy among remembered pedestrians.
#include "server/runtime/replan_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "navigation/kinematics/vehicle_params.hpp"
#include "navigation/mapping/distance_field.hpp"
#include "server/runtime/mission_runner.hpp"
#include "tests/unit/runtime/replan_worlds.hpp"
#include "tests/unit/test_vehicle.hpp"

namespace bisnav {
namespace {

using test::deadEndLane;
using test::grid;
using test::setBox;

// A scan with one beam straight ahead of R (laser at R) hitting at `range`, seen twice.
std::vector<ScanAt> personAhead(const Pose2& car, float range) {
  auto s = std::make_shared<LaserScan>();
  s->angle_min = 0.0;
  s->angle_increment = 0.01f;
  s->ranges = {range};
  return {{s, car}, {s, car}};
}

PlannerOptions options() { return test::replanTestOptions(); }

// Open ground w x h m (0.1 m cells), every cell with x >= wall_x occupied; the car at `start`, the goal
// at `goal`, both heading +x.
test::PlanningWorld openGround(double w, double h, const Vec2& start, const Vec2& goal, double wall_x = 1e9) {
  test::PlanningWorld world;
  world.stored = grid(w, h, 0.1, OccupancyGrid::kFree);
  if (wall_x < w) setBox(world.stored, wall_x, 0.0, w, h, OccupancyGrid::kOccupied);
  world.field = buildDistanceField(world.stored);
  world.req.start = VehicleState{start.x(), start.y(), 0.0, 0.0, 0.0};
  world.req.goal = Pose2{goal.x(), goal.y(), 0.0};
  return world;
}

TEST(ReplanPlanner, ACrowdDetourLeavesFromBesideSomeoneAtTheCarsSide) {
  // Open ground, the goal 25 m ahead; a remembered pedestrian 0.3 m beside the car's left side, his
  // 1.2 m crowd disc over the whole footprint band. The cells kept clear round the start must reach
  // beyond what the planner's footprint check reads there (its boundary discs and the distance field's
  // bilinear neighbours, one cell out), or the start is 'in collision' at any safety margin (session 14:
  // exec_aggressive, 113 of 173 crowd detours over 20 seeds failed INVALID_START / INVALID_GOAL at -0.03..-0.05 m).
  const auto model = test::cycab();
  const double half_width = FootprintBox::of(model->params().footprint).half_width;
  const test::PlanningWorld w = openGround(60.0, 30.0, Vec2(10.05, 15.05), Vec2(35.05, 15.05));
  ReplanPolicy policy;
  policy.crowd = {Vec2(10.55, 15.05 + half_width + 0.3 + 0.25)};
  const ReplanOutcome out = planReplan(model, w.stored, w.field, {}, w.req, options(), policy, 1);
  ASSERT_EQ(out.result.status, PlanStatus::kExact) << out.result.message;
  EXPECT_TRUE(out.crowd_detour);
  // The same person on the goal: the goal stays valid too.
  policy.crowd = {Vec2(35.55, 15.05 + half_width + 0.3 + 0.25)};
  const ReplanOutcome at_goal = planReplan(model, w.stored, w.field, {}, w.req, options(), policy, 1);
  ASSERT_EQ(at_goal.result.status, PlanStatus::kExact) << at_goal.result.message;
}

TEST(ReplanPlanner, StartInsideThePeopleMarginFallsBackToHalfThenNone) {
  const auto model = test::cycab();
  OccupancyGrid stored = grid(40.0, 16.0, 0.1, OccupancyGrid::kFree);
  const DistanceField field = buildDistanceField(stored);
  const Pose2 car{5.05, 8.05, 0.0};
  PlanRequest req;
  req.start = VehicleState{car.x, car.y, car.theta, 0.0, 0.0};
  req.goal = Pose2{30.05, 8.05, 0.0};
  // A person 0.55 m in front of the bumper: grown by 1.0 m or 0.5 m it reaches the car's grown box.
  const ReplanOutcome out = planReplan(model, stored, field, personAhead(car, 2.1f), req, options(), ReplanPolicy{}, 0);
  ASSERT_EQ(out.result.status, PlanStatus::kExact) << out.result.message;
  ASSERT_EQ(out.attempts.size(), 3u);
  EXPECT_EQ(out.attempts[0].status, PlanStatus::kInvalidStart);
  EXPECT_DOUBLE_EQ(out.attempts[0].people_margin_m, 1.0);
  EXPECT_EQ(out.attempts[1].status, PlanStatus::kInvalidStart);
  EXPECT_DOUBLE_EQ(out.attempts[1].people_margin_m, 0.5);
  EXPECT_DOUBLE_EQ(out.people_margin_m, 0.0);
  EXPECT_FALSE(out.forward_only);
  // Nobody in front: the full margin is kept at the first attempt.
  const ReplanOutcome clear = planReplan(model, stored, field, personAhead(car, 12.0f), req, options(), ReplanPolicy{}, 0);
  ASSERT_EQ(clear.result.status, PlanStatus::kExact) << clear.result.message;
  EXPECT_EQ(clear.attempts.size(), 1u);
  EXPECT_DOUBLE_EQ(clear.people_margin_m, 1.0);
}

TEST(ReplanPlanner, LongReverseIsRejectedWhoeverIsRememberedKeptWithinARaisedBound) {
  // Session 14: rejected with nobody remembered too (before, kept: a 64 m blind reverse in zara01 with
  // the walk-in replay met three people who had walked in behind the car). A vehicle that sees behind
  // raises max_reverse_m.
  const auto model = test::cycab();
  const test::PlanningWorld lane = deadEndLane();
  const OccupancyGrid& stored = lane.stored;
  const DistanceField& field = lane.field;
  const PlanRequest& req = lane.req;
  ReplanPolicy policy;
  policy.max_reverse_m = 10.0;
  const ReplanOutcome alone = planReplan(model, stored, field, {}, req, options(), policy, 0);
  EXPECT_EQ(alone.result.status, PlanStatus::kNoPath);
  EXPECT_TRUE(alone.rejected_reverse);
  EXPECT_GT(alone.reverse_m, 10.0);
  EXPECT_NE(alone.result.message.find("bound 10.0"), std::string::npos) << alone.result.message;
  ReplanPolicy raised = policy;
  raised.max_reverse_m = 100.0;
  const ReplanOutcome kept = planReplan(model, stored, field, {}, req, options(), raised, 0);
  ASSERT_EQ(kept.result.status, PlanStatus::kExact) << kept.result.message;
  EXPECT_GT(kept.reverse_m, 10.0);
  EXPECT_FALSE(kept.forward_only);
  EXPECT_FALSE(kept.rejected_reverse);
  EXPECT_GT(reverseLength(kept.result.trajectory), 10.0);
  const ReplanOutcome rejected = planReplan(model, stored, field, {}, req, options(), policy, 2);
  EXPECT_EQ(rejected.result.status, PlanStatus::kNoPath);
  EXPECT_TRUE(rejected.rejected_reverse);
  EXPECT_TRUE(rejected.result.trajectory.samples.empty());
  EXPECT_NE(rejected.result.message.find("rejected: reverses"), std::string::npos) << rejected.result.message;
  // The forward-only search failed (the lane's end), then the one with reverse priced people_reverse_factor
  // still reverses the ~20 m: the goal is only that way.
  ASSERT_GE(rejected.attempts.size(), 2u);
  const ReplanAttempt& fwd = rejected.attempts[rejected.attempts.size() - 2];
  EXPECT_TRUE(fwd.forward_only);
  EXPECT_NE(fwd.status, PlanStatus::kExact);
  EXPECT_DOUBLE_EQ(rejected.attempts.back().reverse_cost_factor, policy.people_reverse_factor);
  EXPECT_FALSE(rejected.short_reverse);
  // A limit above the reverse length keeps it among people too.
  policy.max_reverse_m = 1000.0;
  EXPECT_EQ(planReplan(model, stored, field, {}, req, options(), policy, 2).result.status, PlanStatus::kExact);
}

TEST(ReplanPlanner, AForwardAlternativeReplacesALongReverse) {
  // Open ground, goal 20 m behind the car facing the same way: the plan of least cost reverses
  // 20 m; with the limit the forward-only plan (a loop) is taken instead, even among people.
  const auto model = test::cycab();
  const test::PlanningWorld w = openGround(60.0, 30.0, Vec2(40.0, 15.0), Vec2(20.0, 15.0));
  ReplanPolicy policy;
  policy.max_reverse_m = 2.0;
  const ReplanOutcome out = planReplan(model, w.stored, w.field, {}, w.req, options(), policy, 3);
  ASSERT_EQ(out.result.status, PlanStatus::kExact) << out.result.message;
  EXPECT_GT(out.reverse_m, policy.max_reverse_m);  // the search's plan of least cost reverses straight back
  EXPECT_TRUE(out.forward_only);
  EXPECT_FALSE(out.rejected_reverse);
  EXPECT_DOUBLE_EQ(reverseLength(out.result.trajectory), 0.0);
}

TEST(ReplanPlanner, WithTheNoseAtAWallAmongPeopleTheCarBacksOutAFewMetresInsteadOfReversingAllTheWay) {
  // Open ground, a wall across the field 1.1 m beyond the front bumper, the goal 20 m behind the car
  // facing the same way. The plan of least cost reverses the 20 m straight back; there is no forward plan
  // (the wall); with people remembered that plan used to be rejected, and the car stood. Now the search
  // with reverse priced people_reverse_factor per metre: back out a few metres, then forward loops.
  const auto model = test::cycab();
  const double front = FootprintBox::of(model->params().footprint).x_max;  // R to the front bumper
  const test::PlanningWorld w = openGround(60.0, 40.0, Vec2(40.0, 20.0), Vec2(20.0, 20.0), 40.0 + front + 1.1);
  ReplanPolicy policy;
  policy.max_reverse_m = 10.0;
  const ReplanOutcome out = planReplan(model, w.stored, w.field, {}, w.req, options(), policy, 3);
  ASSERT_EQ(out.result.status, PlanStatus::kExact) << out.result.message;
  EXPECT_TRUE(out.short_reverse);
  EXPECT_FALSE(out.rejected_reverse);
  EXPECT_FALSE(out.forward_only);
  const double back = reverseLength(out.result.trajectory);
  EXPECT_GT(back, 0.0);
  EXPECT_LE(back, policy.max_reverse_m);
  EXPECT_DOUBLE_EQ(out.attempts.back().reverse_cost_factor, policy.people_reverse_factor);
  // The same with the last resort off (factor at the planner's): rejected, as before.
  policy.people_reverse_factor = 1.0;
  const ReplanOutcome off = planReplan(model, w.stored, w.field, {}, w.req, options(), policy, 3);
  EXPECT_EQ(off.result.status, PlanStatus::kNoPath);
  EXPECT_TRUE(off.rejected_reverse);
  // Nobody remembered: the same short back-out. Reversing blind farther than max_reverse_m is the last
  // resort whoever is remembered (session 14, exec_aggressive seed 12: with nobody remembered a 52.9 m
  // reverse plan was kept, and 5 s into it, at 0.73 m/s, the car backed into a pedestrian who had walked
  // in behind it). With the last resort off, the straight reverse is rejected too, kept only within a
  // raised bound.
  const ReplanOutcome alone = planReplan(model, w.stored, w.field, {}, w.req, options(), ReplanPolicy{}, 0);
  ASSERT_EQ(alone.result.status, PlanStatus::kExact);
  EXPECT_TRUE(alone.short_reverse);
  EXPECT_LE(alone.reverse_m, ReplanPolicy{}.max_reverse_m);
  ReplanPolicy no_resort;
  no_resort.people_reverse_factor = 1.0;
  EXPECT_TRUE(planReplan(model, w.stored, w.field, {}, w.req, options(), no_resort, 0).rejected_reverse);
  no_resort.max_reverse_m = 100.0;
  const ReplanOutcome straight = planReplan(model, w.stored, w.field, {}, w.req, options(), no_resort, 0);
  ASSERT_EQ(straight.result.status, PlanStatus::kExact);
  EXPECT_FALSE(straight.short_reverse);
  EXPECT_GT(straight.reverse_m, 10.0);
}

TEST(ReplanPlanner, AStartWhoseNoseIsInTheStoredMapsCellsIsPlannedFromWhereTheCarStands) {
  // Open ground, a wall across the field, the car's front bumper 0.04 m INTO the wall's mapped cells (the
  // estimate a few cm into a parked car's mapped cells), the goal 20 m behind. The car stands there, so
  // those cells are a map or localisation error: freed for the replan, the plan backs out. Without that
  // every attempt was INVALID_START, whatever the margins (session 16, uni_examples seed 16: 62 replans).
  const auto model = test::cycab();
  const double front = FootprintBox::of(model->params().footprint).x_max;
  const test::PlanningWorld w = openGround(60.0, 40.0, Vec2(40.0, 20.0), Vec2(20.0, 20.0), 40.0 + front - 0.04);
  const ReplanOutcome out = planReplan(model, w.stored, w.field, {}, w.req, options(), ReplanPolicy{}, 0);
  ASSERT_EQ(out.result.status, PlanStatus::kExact) << out.result.message;
  EXPECT_TRUE(out.freed_start);
  EXPECT_EQ(out.result.trajectory.samples.front().direction, -1);  // backs out of the wall first
  // The same car 1.1 m back from the wall: nothing under it, nothing freed.
  const test::PlanningWorld clear = openGround(60.0, 40.0, Vec2(40.0, 20.0), Vec2(20.0, 20.0), 40.0 + front + 1.1);
  const ReplanOutcome normal = planReplan(model, clear.stored, clear.field, {}, clear.req, options(), ReplanPolicy{}, 0);
  ASSERT_EQ(normal.result.status, PlanStatus::kExact) << normal.result.message;
  EXPECT_FALSE(normal.freed_start);
  // 0.12 m back from the wall (inside the safety margin, not in collision): nothing freed either, the
  // usual no-safety-margin retry leaves from there.
  const test::PlanningWorld near = openGround(60.0, 40.0, Vec2(40.0, 20.0), Vec2(20.0, 20.0), 40.0 + front + 0.12);
  const ReplanOutcome close = planReplan(model, near.stored, near.field, {}, near.req, options(), ReplanPolicy{}, 0);
  EXPECT_FALSE(close.freed_start);
}

TEST(ReplanObstacles, FreeFootprintFreesOnlyTheCellsUnderTheGrownBox) {
  OccupancyGrid g = grid(10.0, 10.0, 0.1, OccupancyGrid::kOccupied);
  const FootprintBox box{-0.35, 1.55, 0.6};
  const int freed = freeFootprint(g, box, Pose2{5.0, 5.0, 0.0}, 0.1);
  EXPECT_NEAR(freed, (1.9 + 0.2) * (1.2 + 0.2) / 0.01, 60.0);  // about the grown box's cells
  EXPECT_EQ(g.at(g.geometry.col(5.5), g.geometry.row(5.0)), OccupancyGrid::kFree);  // inside
  EXPECT_EQ(g.at(g.geometry.col(5.5), g.geometry.row(5.85)), OccupancyGrid::kOccupied);  // 0.25 m beside it
  EXPECT_EQ(g.at(g.geometry.col(7.0), g.geometry.row(5.0)), OccupancyGrid::kOccupied);  // 0.35 m ahead of it
}

TEST(ReplanPlanner, ForwardFirstPlansForwardWhileTheReverseGateHolds) {
  // Open ground, goal 4 m straight behind the car facing the same way: the plan of least cost backs up
  // 4 m (within max_reverse_m, so kept); while the runner's reverse gate holds reverse (people near out
  // of the laser's view) that plan could not move, and forward_first takes the forward loop instead.
  const auto model = test::cycab();
  OccupancyGrid stored = grid(60.0, 30.0, 0.1, OccupancyGrid::kFree);
  const DistanceField field = buildDistanceField(stored);
  PlanRequest req;
  req.start = VehicleState{40.0, 15.0, 0.0, 0.0, 0.0};
  req.goal = Pose2{36.0, 15.0, 0.0};
  ReplanPolicy policy;
  const ReplanOutcome usual = planReplan(model, stored, field, {}, req, options(), policy, 3);
  ASSERT_EQ(usual.result.status, PlanStatus::kExact) << usual.result.message;
  EXPECT_GT(reverseLength(usual.result.trajectory), 1.0);
  EXPECT_FALSE(usual.forward_only);
  policy.forward_first = true;
  const ReplanOutcome fwd = planReplan(model, stored, field, {}, req, options(), policy, 3);
  ASSERT_EQ(fwd.result.status, PlanStatus::kExact) << fwd.result.message;
  EXPECT_TRUE(fwd.forward_only);
  EXPECT_DOUBLE_EQ(reverseLength(fwd.result.trajectory), 0.0);
  ASSERT_FALSE(fwd.attempts.empty());
  EXPECT_TRUE(fwd.attempts.front().forward_only);
}

TEST(ReplanPlanner, ForwardFirstFallsBackToTheUsualPolicyWhenNoForwardPlanExists) {
  // The dead-end lane: no forward plan; forward_first then plans as before (the reverse kept within
  // max_reverse_m), without repeating the forward-only search.
  const auto model = test::cycab();
  const test::PlanningWorld lane = deadEndLane();
  const OccupancyGrid& stored = lane.stored;
  const DistanceField& field = lane.field;
  const PlanRequest& req = lane.req;
  ReplanPolicy policy;
  policy.max_reverse_m = 1000.0;
  policy.people_margin_m = 0.0;  // one attempt per search (no people here)
  policy.forward_first = true;
  const ReplanOutcome out = planReplan(model, stored, field, {}, req, options(), policy, 2);
  ASSERT_EQ(out.result.status, PlanStatus::kExact) << out.result.message;
  EXPECT_FALSE(out.forward_only);
  EXPECT_GT(out.reverse_m, 10.0);
  ASSERT_GE(out.attempts.size(), 2u);
  EXPECT_TRUE(out.attempts.front().forward_only);
  EXPECT_FALSE(out.attempts.back().forward_only);
  int forward_attempts = 0;
  for (const ReplanAttempt& a : out.attempts) forward_attempts += a.forward_only ? 1 : 0;
  // One forward-only search with the recent scans, one on the stored map alone; not repeated after the
  // reverse plan.
  EXPECT_EQ(forward_attempts, 2);
  EXPECT_TRUE(out.attempts[1].stored_only);
  EXPECT_FALSE(out.stored_only);
}

TEST(ReplanPlanner, ForwardFirstSearchesTheStoredMapWithItsOwnExpansionBudget) {
  // Two lanes round an 8 m island (a car-park row), the goal in the other lane facing the way the car
  // came: the forward way is a loop. Under the reverse gate the stored-map forward search gets
  // forward_search_iterations; with the planner's own (small) budget alone it finds none, and the usual
  // policy's plan (it reverses among remembered people) is not what forward_first is for.
  const auto model = test::cycab();
  OccupancyGrid stored = grid(50.0, 24.0, 0.1, OccupancyGrid::kOccupied);
  setBox(stored, 0.5, 0.5, 49.5, 23.5, OccupancyGrid::kFree);
  setBox(stored, 6.0, 8.0, 44.0, 16.0, OccupancyGrid::kOccupied);
  const DistanceField field = buildDistanceField(stored);
  PlanRequest req;
  req.start = VehicleState{10.0, 4.25, 0.0, 0.0, 0.0};
  req.goal = Pose2{14.0, 19.75, M_PI};
  PlannerOptions po = options();
  po.search_iterations = 2000;
  ReplanPolicy policy;
  policy.people_margin_m = 0.0;
  policy.forward_first = true;
  policy.forward_search_iterations = 2000;
  const ReplanOutcome small = planReplan(model, stored, field, {}, req, po, policy, 3);
  EXPECT_FALSE(small.stored_only);
  // The stored-map forward search did run, and found nothing in 2000 expansions.
  bool tried_stored = false;
  for (const ReplanAttempt& a : small.attempts)
    tried_stored = tried_stored || (a.stored_only && a.forward_only && a.status != PlanStatus::kExact);
  EXPECT_TRUE(tried_stored);
  policy.forward_search_iterations = 200000;
  const ReplanOutcome big = planReplan(model, stored, field, {}, req, po, policy, 3);
  ASSERT_EQ(big.result.status, PlanStatus::kExact) << big.result.message;
  EXPECT_TRUE(big.forward_only);
  EXPECT_TRUE(big.stored_only);
  EXPECT_DOUBLE_EQ(reverseLength(big.result.trajectory), 0.0);
}

TEST(ReplanPlanner, PolicyForARunnerTakesTheConfigurationAndNoGateWithoutARunner) {
  const ReplanPolicy p = replanPolicyFor(nullptr, ReplanRequest{}, 0.7, 4.0, 12345);
  EXPECT_EQ(p.people_margin_m, 0.7);
  EXPECT_EQ(p.max_reverse_m, 4.0);
  EXPECT_EQ(p.forward_search_iterations, 12345);
  EXPECT_FALSE(p.forward_first);
}

TEST(ReplanPlanner, ForwardFirstPlansThroughMovingPeopleOnTheStoredMapWhenTheyFillTheWay) {
  // A 3 m wide corridor; the recent scans show people standing across it 4 m ahead (the crowd's
  // snapshot). With them as obstacles there is no plan at all; under the reverse gate (forward_first)
  // the forward plan on the stored map alone is taken: the people move, the runner handles them.
  const auto model = test::cycab();
  OccupancyGrid stored = grid(44.0, 16.0, 0.1, OccupancyGrid::kOccupied);
  setBox(stored, 0.5, 6.5, 43.5, 9.5, OccupancyGrid::kFree);
  const DistanceField field = buildDistanceField(stored);
  const Pose2 car{10.0, 8.0, 0.0};
  auto s = std::make_shared<LaserScan>();
  s->angle_min = -0.6;
  s->angle_increment = 0.01;
  for (double a = -0.6; a <= 0.6 + 1e-9; a += 0.01)
    s->ranges.push_back(std::fabs(4.0 * std::tan(a)) < 1.45 ? static_cast<float>(4.0 / std::cos(a)) : std::nanf(""));
  const std::vector<ScanAt> crowd{{s, car}, {s, car}};
  PlanRequest req;
  req.start = VehicleState{car.x, car.y, car.theta, 0.0, 0.0};
  req.goal = Pose2{30.0, 8.0, 0.0};
  ReplanPolicy policy;
  const ReplanOutcome usual = planReplan(model, stored, field, crowd, req, options(), policy, 5);
  EXPECT_NE(usual.result.status, PlanStatus::kExact);
  policy.forward_first = true;
  const ReplanOutcome fwd = planReplan(model, stored, field, crowd, req, options(), policy, 5);
  ASSERT_EQ(fwd.result.status, PlanStatus::kExact) << fwd.result.message;
  EXPECT_TRUE(fwd.forward_only);
  EXPECT_TRUE(fwd.stored_only);
  EXPECT_DOUBLE_EQ(reverseLength(fwd.result.trajectory), 0.0);
  ASSERT_FALSE(fwd.attempts.empty());
  EXPECT_TRUE(fwd.attempts.back().stored_only);
}

}  // namespace
}  // namespace bisnav
