// Crowd detour (crowd_detour.hpp): who counts as a crowd in the path ahead, when the check fires, and
// the detour plan round the crowd (replan_planner.hpp) - taken, refused when too long, and the car
// keeps its plan when there is no way round.
#include "server/runtime/crowd_detour.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "navigation/mapping/distance_field.hpp"
#include "server/runtime/mission_runner.hpp"
#include "server/runtime/replan_planner.hpp"
#include "tests/unit/runtime/replan_worlds.hpp"
#include "tests/unit/test_scans.hpp"
#include "tests/unit/test_vehicle.hpp"

namespace bisnav {
namespace {

using test::scanWithDisc;

constexpr double kRear = -0.35, kHalf = 0.6;

// A straight plan along +x from the origin at 1 m/s for `seconds`.
Trajectory straightPlan(double seconds) {
  Trajectory t;
  t.dt = 0.05;
  const int n = static_cast<int>(std::lround(seconds / t.dt)) + 1;
  for (int i = 0; i < n; ++i) {
    TrajectorySample s;
    s.t = i * t.dt;
    s.s = s.t;
    s.y = Vec2(s.t, 0.0);
    s.state.x = s.t;
    s.state.v = 1.0;
    t.samples.push_back(s);
  }
  t.length = t.samples.back().s;
  return t;
}

// The car at the origin looking along +x sees each of `people` (standing) on its own for 4 scans, one
// after the other from t0, so that nobody hides anybody: the memory remembers them all.
void remember(BlindZoneGuard& guard, const std::vector<Vec2>& people, double t0, double* now, std::uint32_t id_base = 0) {
  double t = t0;
  for (std::size_t i = 0; i < people.size(); ++i) {
    TrackerOptions o;
    o.first_id = 1000u * (id_base + static_cast<std::uint32_t>(i + 1));
    MovingObstacleTracker tracker(o);
    for (int k = 0; k < 4; ++k, t += 0.05) {
      tracker.update(scanWithDisc(people[i], t), Pose2{});
      guard.observe(tracker, t);
    }
  }
  *now = t;
}

TEST(CrowdDetour, CountsThePeopleInTheCorridorOfThePathAheadOnly) {
  BlindZoneGuard guard(BlindZoneOptions{}, kRear, kHalf);
  const std::vector<Vec2> in_corridor{{8, -1.5}, {11, 1.0}, {14, 0.0}, {17, -1.8}, {19, 1.9}};
  std::vector<Vec2> all = in_corridor;
  all.insert(all.end(), {{12, 2.6}, {16, -3.0}, {0.3, 1.2}, {23, 0.0}});  // beside, beside, level with the car, beyond look_ahead_m
  double now = 0.0;
  remember(guard, all, 0.0, &now);
  ASSERT_EQ(guard.remembered(), static_cast<int>(all.size()));
  CrowdDetourOptions o;
  o.look_ahead_m = 20.0;
  o.corridor_half_width_m = 2.0;  // a 4 m corridor (the geometry of the people above)
  const CrowdAheadMonitor m(o);
  const Trajectory plan = straightPlan(60.0);
  EXPECT_EQ(m.count(plan, 0.0, guard, now), static_cast<int>(in_corridor.size()));
  // Farther along the plan the ones now behind the nominal point (+ skip_m) no longer count, and the
  // one beyond look_ahead_m does.
  EXPECT_EQ(m.count(plan, 11.0, guard, now), 4);  // path from x = 13: not the first two
  // Sightings older than max_age_s do not count.
  EXPECT_EQ(m.count(plan, 0.0, guard, now + o.max_age_s + 0.01), 0);
  // A corridor of 3.5 m each side takes everyone (the last one is 3 m beyond its end, the one level with
  // the car 2.1 m from its start at skip_m).
  o.corridor_half_width_m = 3.5;
  EXPECT_EQ(CrowdAheadMonitor(o).count(plan, 0.0, guard, now), static_cast<int>(all.size()));
}

TEST(CrowdDetour, PeopleBehindAWallBesideTheLaneDoNotCount) {
  BlindZoneGuard guard(BlindZoneOptions{}, kRear, kHalf);
  // Two in the lane (y -2..2), three on a pavement beyond a 0.5 m wall at y 2.2..2.7.
  const std::vector<Vec2> people{{8, -1.0}, {12, 1.2}, {10, 3.3}, {14, 3.5}, {17, 3.2}};
  double now = 0.0;
  remember(guard, people, 0.0, &now);
  ASSERT_EQ(guard.remembered(), 5);
  OccupancyGrid g = test::grid(30.0, 10.0, 0.1, OccupancyGrid::kFree);
  g.geometry.origin = Vec2(-5.0, -5.0);
  test::setBox(g, -5.0, 2.2, 25.0, 2.7, OccupancyGrid::kOccupied);
  const DistanceField map = buildDistanceField(g);
  CrowdDetourOptions o;
  o.look_ahead_m = 20.0;
  const CrowdAheadMonitor m(o);  // the 4 m corridor reaches the pavement
  const Trajectory plan = straightPlan(60.0);
  EXPECT_EQ(m.count(plan, 0.0, guard, now), 5);
  EXPECT_EQ(m.count(plan, 0.0, guard, now, &map), 2);
  // A gap in the wall beside the one at x = 14: a free line from the path, so he counts.
  test::setBox(g, 13.0, 2.2, 15.0, 2.7, OccupancyGrid::kFree);
  const DistanceField gap = buildDistanceField(g);
  EXPECT_EQ(m.count(plan, 0.0, guard, now, &gap), 3);
}

TEST(CrowdDetour, FiresOnceTheCountHoldsThenStaysQuietForTheCooldown) {
  CrowdDetourOptions o;
  o.min_pedestrians = 3;
  o.persist_s = 0.5;
  o.cooldown_s = 2.0;
  CrowdAheadMonitor m(o);
  const double dt = 0.05;
  int fired_at = -1;
  for (int k = 0; k < 40 && fired_at < 0; ++k)
    if (m.update(k % 6 == 5 ? 2 : 3, dt)) fired_at = k;  // a dip below min_pedestrians restarts the count
  EXPECT_EQ(fired_at, -1);
  EXPECT_FALSE(m.update(0, dt));
  for (int k = 0; k < 40 && fired_at < 0; ++k)
    if (m.update(3, dt)) fired_at = k;
  EXPECT_EQ(fired_at, 9);  // 10 ticks = persist_s
  int again = -1;
  for (int k = 0; k < 100 && again < 0; ++k)
    if (m.update(5, dt)) again = k;
  EXPECT_EQ(again, 39);  // the cooldown (40 ticks) overlaps the new persistence
  o.enabled = false;
  CrowdAheadMonitor off(o);
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(off.update(50, dt));
}

TEST(CrowdDetour, TheSnapshotHoldsTheFreshSightingsAndTheRemainingLengthIsTheArcLeft) {
  BlindZoneGuard guard(BlindZoneOptions{}, kRear, kHalf);
  double now = 0.0;
  remember(guard, {{5, 0}, {6, 2}}, 0.0, &now);
  const double later = now;
  remember(guard, {{7, -1}}, now + 3.0, &now, 10);  // the first two are now 3.2 s old
  CrowdSnapshot snap;
  fillCrowd(guard, now, 2.0, snap);
  ASSERT_EQ(snap.n, 1);
  EXPECT_NEAR(snap.positions[0].x(), 7.0, 0.3);
  fillCrowd(guard, now, now - later + 1.0, snap);
  EXPECT_EQ(snap.n, 3);
  const Trajectory plan = straightPlan(30.0);
  EXPECT_NEAR(remainingLength(plan, 0.0), 30.0, 1e-9);
  EXPECT_NEAR(remainingLength(plan, 12.5), 17.5, 1e-9);
  EXPECT_NEAR(remainingLength(plan, 99.0), 0.0, 1e-9);
  EXPECT_NEAR(remainingLength(plan, 1e300), 0.0, 1e-9);  // clamped before the index conversion
  EXPECT_NEAR(remainingLength(plan, std::nan("")), 30.0, 1e-9);
  EXPECT_EQ(CrowdAheadMonitor().count(Trajectory{}, 0.0, guard, now), 0);
}

// Two rooms joined by two parallel lanes: lane A (y 5..11) straight from the start to the goal, lane B
// (y 19..25) the way round.
test::PlanningWorld twoLanes() {
  test::PlanningWorld w;
  w.stored = test::grid(52.0, 30.0, 0.2, OccupancyGrid::kOccupied);
  test::setBox(w.stored, 0.5, 0.5, 12.0, 29.5, OccupancyGrid::kFree);
  test::setBox(w.stored, 40.0, 0.5, 51.5, 29.5, OccupancyGrid::kFree);
  test::setBox(w.stored, 12.0, 5.0, 40.0, 11.0, OccupancyGrid::kFree);
  test::setBox(w.stored, 12.0, 19.0, 40.0, 25.0, OccupancyGrid::kFree);
  w.field = buildDistanceField(w.stored);
  w.req.start = VehicleState{6.0, 8.0, 0.0, 0.0, 0.0};
  w.req.goal = Pose2{46.0, 8.0, 0.0};
  return w;
}

PlannerOptions plannerOptions() { return test::replanTestOptions(20.0); }

double maxY(const Trajectory& t) {
  double y = -1e9;
  for (const TrajectorySample& s : t.samples) y = std::max(y, s.state.y);
  return y;
}

const std::vector<Vec2> kCrowdInLaneA{{24, 6.5}, {24, 8}, {24, 9.5}, {27, 6.5}, {27, 8}, {27, 9.5}};

TEST(CrowdDetour, TheDetourTakesTheOtherLaneClearOfTheCrowd) {
  const auto model = test::cycab();
  const test::PlanningWorld w = twoLanes();
  const ReplanOutcome direct = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), ReplanPolicy{}, 0);
  ASSERT_EQ(direct.result.status, PlanStatus::kExact) << direct.result.message;
  EXPECT_LT(maxY(direct.result.trajectory), 12.0);  // lane A
  EXPECT_FALSE(direct.crowd_detour);
  ReplanPolicy policy;
  policy.crowd = kCrowdInLaneA;
  const ReplanOutcome round = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  ASSERT_EQ(round.result.status, PlanStatus::kExact) << round.result.message;
  EXPECT_TRUE(round.crowd_detour);
  EXPECT_GT(maxY(round.result.trajectory), 18.0);  // lane B
  EXPECT_GT(round.result.length_m, direct.result.length_m);
  double closest = 1e9;
  for (const TrajectorySample& s : round.result.trajectory.samples)
    for (const Vec2& p : kCrowdInLaneA) closest = std::min(closest, (Vec2(s.state.x, s.state.y) - p).norm());
  EXPECT_GT(closest, policy.crowd_radius_m);
}

TEST(CrowdDetour, ATooLongDetourOrNoWayRoundLeavesTheCarOnItsPlan) {
  const auto model = test::cycab();
  const test::PlanningWorld w = twoLanes();
  ReplanPolicy policy;
  policy.crowd = kCrowdInLaneA;
  policy.max_length_m = 45.0;  // the way round lane B is longer
  const ReplanOutcome longer = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  EXPECT_EQ(longer.result.status, PlanStatus::kNoPath);
  EXPECT_FALSE(longer.crowd_detour);
  EXPECT_TRUE(longer.result.trajectory.samples.empty());
  EXPECT_NE(longer.result.message.find("detour round the crowd"), std::string::npos) << longer.result.message;
  // Both lanes full: no detour.
  policy.max_length_m = 0.0;
  for (const Vec2& p : kCrowdInLaneA) policy.crowd.push_back(p + Vec2(0.0, 14.0));
  const ReplanOutcome none = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  EXPECT_NE(none.result.status, PlanStatus::kExact);
  EXPECT_FALSE(none.crowd_detour);
}

TEST(CrowdDetour, AReversingDetourIsTakenWithinMaxReverseUnlessTheReverseGateHolds) {
  // test::deadEndLane: the only way reverses about 20 m; somebody stands in the room's far corner.
  const auto model = test::cycab();
  const test::PlanningWorld w = test::deadEndLane();
  ReplanPolicy policy;
  policy.crowd = {Vec2(2.0, 14.0)};
  policy.max_reverse_m = 40.0;
  policy.crowd_max_reverse_m = 40.0;
  const ReplanOutcome back = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  ASSERT_EQ(back.result.status, PlanStatus::kExact) << back.result.message;
  EXPECT_TRUE(back.crowd_detour);
  EXPECT_FALSE(back.forward_only);
  EXPECT_GT(back.reverse_m, 10.0);
  EXPECT_NEAR(reverseLength(back.result.trajectory), back.reverse_m, 1e-9);
  // Farther than max_reverse_m, or than the detour's own bound (CrowdDetourOptions::max_reverse_m, 3 m by
  // default), or the reverse gate holds: forward only, and there is no forward way.
  policy.max_reverse_m = 10.0;
  const ReplanOutcome bounded = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  EXPECT_NE(bounded.result.status, PlanStatus::kExact);
  EXPECT_FALSE(bounded.crowd_detour);
  EXPECT_TRUE(bounded.attempts.back().forward_only);
  policy.max_reverse_m = 40.0;
  policy.crowd_max_reverse_m = CrowdDetourOptions{}.max_reverse_m;
  const ReplanOutcome crowd_bound = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  EXPECT_NE(crowd_bound.result.status, PlanStatus::kExact);
  EXPECT_FALSE(crowd_bound.crowd_detour);
  EXPECT_TRUE(crowd_bound.attempts.back().forward_only);
  // The detour's search prices reverse at people_reverse_factor.
  EXPECT_DOUBLE_EQ(crowd_bound.attempts.front().reverse_cost_factor, policy.people_reverse_factor);
  policy.crowd_max_reverse_m = 40.0;
  policy.max_reverse_m = 40.0;
  policy.forward_first = true;
  const ReplanOutcome gated = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 3);
  EXPECT_NE(gated.result.status, PlanStatus::kExact);
  ASSERT_EQ(gated.attempts.size(), 1u);
  EXPECT_TRUE(gated.attempts.front().forward_only);
}

TEST(CrowdDetour, ThePolicyCarriesTheRequestsCrowdAndLengthBound) {
  ReplanRequest req;
  req.reason = ReplanReason::kCrowdAhead;
  req.crowd.n = 2;
  req.crowd.positions[0] = Vec2(1, 2);
  req.crowd.positions[1] = Vec2(3, 4);
  req.remaining_m = 40.0;
  const ReplanPolicy p = replanPolicyFor(nullptr, req, 1.0, 10.0, 0);
  ASSERT_EQ(p.crowd.size(), 2u);
  EXPECT_EQ(p.crowd[1], Vec2(3, 4));
  EXPECT_DOUBLE_EQ(p.max_length_m, 40.0 + CrowdDetourOptions{}.max_extra_m);
  EXPECT_DOUBLE_EQ(p.crowd_radius_m, CrowdDetourOptions{}.disc_radius_m);
  EXPECT_DOUBLE_EQ(p.crowd_max_reverse_m, CrowdDetourOptions{}.max_reverse_m);
  EXPECT_FALSE(p.crowd_fallback);
  // Another reason with a crowd (a taken detour's, remembered by the runner): round it first within the
  // same bound, the ordinary sequence when there is no way round or only a longer one.
  req.reason = ReplanReason::kBlocked;
  const ReplanPolicy kept = replanPolicyFor(nullptr, req, 1.0, 10.0, 0);
  ASSERT_EQ(kept.crowd.size(), 2u);
  EXPECT_TRUE(kept.crowd_fallback);
  EXPECT_DOUBLE_EQ(kept.max_length_m, 40.0 + CrowdDetourOptions{}.max_extra_m);
  req.crowd.n = 0;  // no crowd: as before
  EXPECT_TRUE(replanPolicyFor(nullptr, req, 1.0, 10.0, 0).crowd.empty());
}

TEST(CrowdDetour, ARememberedCrowdIsGoneRoundAndWithoutAWayRoundTheOrdinaryPlanFollows) {
  const auto model = test::cycab();
  const test::PlanningWorld w = twoLanes();
  ReplanPolicy policy;
  policy.crowd = kCrowdInLaneA;
  policy.crowd_fallback = true;
  const ReplanOutcome round = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  ASSERT_EQ(round.result.status, PlanStatus::kExact) << round.result.message;
  EXPECT_TRUE(round.crowd_detour);
  EXPECT_GT(maxY(round.result.trajectory), 18.0);  // lane B
  // Both lanes full: no way round, so the ordinary plan (lane A) after the crowd attempt.
  for (const Vec2& p : kCrowdInLaneA) policy.crowd.push_back(p + Vec2(0.0, 14.0));
  const ReplanOutcome fallback = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  ASSERT_EQ(fallback.result.status, PlanStatus::kExact) << fallback.result.message;
  EXPECT_FALSE(fallback.crowd_detour);
  EXPECT_LT(maxY(fallback.result.trajectory), 12.0);
  EXPECT_GE(fallback.attempts.size(), 2u);
  EXPECT_NE(fallback.attempts.front().status, PlanStatus::kExact);
  // A way round longer than the bound: the ordinary plan too.
  policy.crowd = kCrowdInLaneA;
  policy.max_length_m = 45.0;
  const ReplanOutcome bounded = planReplan(model, w.stored, w.field, {}, w.req, plannerOptions(), policy, 0);
  ASSERT_EQ(bounded.result.status, PlanStatus::kExact) << bounded.result.message;
  EXPECT_FALSE(bounded.crowd_detour);
  EXPECT_LT(maxY(bounded.result.trajectory), 12.0);
}

}  // namespace
}  // namespace bisnav
