// Crowd creep (navigation/avoidance/crowd_creep.hpp): the swept-footprint check and the "people
// around" condition.
#include "navigation/avoidance/crowd_creep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/unit/test_scans.hpp"

namespace bisnav {
namespace {

using test::scanWithDisc;

constexpr double kFront = 1.55, kRear = -0.35, kHalf = 0.6;

CrowdCreep creep() { return CrowdCreep(CreepOptions{}, kRear, kFront, kHalf); }

TEST(CrowdCreep, StraightSweepStopsAtTheFirstReturnInTheGrownFootprint) {
  const CrowdCreep c = creep();
  const double m = c.options().lateral_margin;
  // A return 0.4 m ahead of the grown front edge on the axis: free 0.4 m (within one step).
  const std::vector<Vec2> ahead{Vec2(kFront + m + 0.4, 0.0)};
  EXPECT_NEAR(c.sweptFree(ahead, 1, true, Vec2::Zero(), 1.0), 0.4, c.options().step_m + 1e-9);
  // Capped at max_len when it is farther.
  EXPECT_DOUBLE_EQ(c.sweptFree(ahead, 1, true, Vec2::Zero(), 0.3), 0.3);
  // Beside the corridor (beyond half width + margin): never in the way of a straight sweep.
  const std::vector<Vec2> beside{Vec2(kFront + 0.2, kHalf + m + 0.05)};
  EXPECT_DOUBLE_EQ(c.sweptFree(beside, 1, true, Vec2::Zero(), 1.0), 1.0);
  // Already inside the grown footprint (a pedestrian against the bumper): 0.
  const std::vector<Vec2> touching{Vec2(kFront + 0.05, 0.3)};
  EXPECT_DOUBLE_EQ(c.sweptFree(touching, 1, true, Vec2::Zero(), 1.0), 0.0);
  // Only the first `count` points count.
  const std::vector<Vec2> two{Vec2(5.0, 0.0), Vec2(kFront + 0.05, 0.0)};
  EXPECT_DOUBLE_EQ(c.sweptFree(two, 1, true, Vec2::Zero(), 1.0), 1.0);
  EXPECT_DOUBLE_EQ(c.sweptFree(two, 2, true, Vec2::Zero(), 1.0), 0.0);
}

TEST(CrowdCreep, TurningSweepFollowsTheArcNotTheStraightCorridor) {
  const CrowdCreep c = creep();
  // Centre of rotation 2 m to the left of R: the front swings left. A return just left of the grown
  // front-left corner is off the straight corridor's sides but in the arc's way; one straight ahead on
  // the right edge is in the straight corridor's way but the front swings away from it.
  const Vec2 icr(0.0, 2.0);
  const double m = c.options().lateral_margin;
  const std::vector<Vec2> left{Vec2(kFront + m + 0.15, kHalf + m + 0.1)};
  EXPECT_DOUBLE_EQ(c.sweptFree(left, 1, true, Vec2::Zero(), 0.6), 0.6);
  EXPECT_LT(c.sweptFree(left, 1, false, icr, 0.6), 0.6);
  const std::vector<Vec2> right{Vec2(kFront + m + 0.3, -(kHalf + m) + 0.02)};
  EXPECT_LT(c.sweptFree(right, 1, true, Vec2::Zero(), 0.6), 0.6);
  EXPECT_DOUBLE_EQ(c.sweptFree(right, 1, false, icr, 0.6), 0.6);
  // Mirror: centre on the right.
  const std::vector<Vec2> left_m{Vec2(kFront + m + 0.15, -(kHalf + m + 0.1))};
  EXPECT_LT(c.sweptFree(left_m, 1, false, Vec2(0.0, -2.0), 0.6), 0.6);
}

TEST(CrowdCreep, PeopleNearCountsFreshSightingsWithinTheRadius) {
  const CrowdCreep c = creep();
  MovingObstacleTracker tracker;
  BlindZoneGuard guard(BlindZoneOptions{}, kRear, kHalf);
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.1 * k;
    tracker.update(scanWithDisc(Vec2(4.0, 1.0), t), Pose2{});
    guard.observe(tracker, t);
  }
  ASSERT_EQ(guard.remembered(), 1);
  EXPECT_EQ(c.peopleNear(guard, Pose2{}, 1.0), 1);
  // Far from the car, or not seen for longer than people_fresh_s: no crowd.
  EXPECT_EQ(c.peopleNear(guard, Pose2{-c.options().people_radius, 0.0, 0.0}, 1.0), 0);
  EXPECT_EQ(c.peopleNear(guard, Pose2{}, 1.0 + c.options().people_fresh_s + 0.1), 0);
}

}  // namespace
}  // namespace bisnav
