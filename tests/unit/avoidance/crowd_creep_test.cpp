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

// Condition 4: the unseen sides and rear of a turning car move sideways at u kappa |x - icr_x|, largest
// at the bumper farther from the ICR; the cap keeps that at side_closing_max.
TEST(CrowdCreep, SideSwingCapKeepsTheUnseenSidesBelowTheSideClosingBound) {
  const CrowdCreep c = creep();
  const double vmax = c.options().side_closing_max;
  // Straight: the sides move along themselves, no cap.
  EXPECT_TRUE(std::isinf(c.sideSwingSpeedCap(0.0, 0.6)));
  // The CyCab at full lock (phi 0.35, dual steering k = -1, L = 1.2): ICR at x = 0.6, |F - ICR| =
  // 0.6 / sin(0.35) = 1.75 m, kappa = 0.572 rad/m; the bumpers are 0.95 m from the ICR's x, so the
  // cap is 0.04 / (0.572 * 0.95) = 0.074 m/s (below the 0.1 m/s creep threshold: no creep at full lock).
  const double kappa = std::sin(0.35) / 0.6;
  const double cap = c.sideSwingSpeedCap(kappa, 0.6);
  EXPECT_NEAR(cap, vmax / (kappa * 0.95), 1e-12);
  EXPECT_LT(cap, 0.1);
  // Either direction of turn; at that speed no point of the sides moves faster than the bound.
  EXPECT_DOUBLE_EQ(c.sideSwingSpeedCap(-kappa, 0.6), cap);
  for (double x = kRear; x <= kFront + 1e-9; x += 0.05) EXPECT_LE(cap * kappa * std::fabs(x - 0.6), vmax + 1e-12);
  // An ordinary car (ICR on the rear axle, x = 0): the front bumper is the far end (1.55 m).
  EXPECT_NEAR(c.sideSwingSpeedCap(0.5, 0.0), vmax / (0.5 * 1.55), 1e-12);
  // A gentle turn (phi 0.05) keeps the full creep speed.
  EXPECT_GT(c.sideSwingSpeedCap(std::sin(0.05) / 0.6, 0.6), c.options().speed);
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
