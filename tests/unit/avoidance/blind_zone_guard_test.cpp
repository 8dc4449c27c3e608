// Blind-zone guard (reverse speed cap from remembered tracks): a pedestrian seen ahead is still
// accounted for once the car faces away from it; the cap stops the car before it; forward speeds and
// pedestrians outside the corridor are not limited; sightings are forgotten after memory_s.
#include "navigation/avoidance/blind_zone_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/test_scans.hpp"

namespace bisnav {
namespace {

using test::scanWithDisc;

// The tracker and the guard after 1 s of a pedestrian standing at p (map = vehicle frame at the origin).
struct Seen {
  MovingObstacleTracker tracker;
  BlindZoneGuard guard{BlindZoneOptions{}, -0.5, 0.6};
  explicit Seen(const Vec2& p) {
    for (int k = 0; k <= 10; ++k) {
      tracker.update(scanWithDisc(p, 0.1 * k), Pose2{});
      guard.observe(tracker, 0.1 * k);
    }
  }
};

TEST(BlindZoneGuard, RemembersAPedestrianNowBehindTheCar) {
  Seen s(Vec2(3.0, 0.0));
  ASSERT_EQ(s.guard.remembered(), 1);
  // The car turned to face away (heading pi at the origin): the pedestrian is 3 m behind R.
  const Pose2 turned{0.0, 0.0, M_PI};
  const double c = s.guard.rearClearance(turned, 1.0);
  // Tracked position ~ the disc's visible-surface centroid (a little nearer than 3 m); rear bumper at -0.5.
  EXPECT_GT(c, 1.8);
  EXPECT_LT(c, 2.3);
  const double v = s.guard.limitReverse(-1.5, c);
  EXPECT_LT(v, 0.0);
  EXPECT_GT(v, -1.5);   // capped (about 1.1 m/s for 2 m)
  EXPECT_EQ(s.guard.limitReverse(0.8, c), 0.8);  // forward: the laser's business
  // The cap lets the car stop before the pedestrian: v^2/(2a) + v tau = c - stop_distance.
  const BlindZoneOptions& o = s.guard.options();
  EXPECT_NEAR(v * v / (2.0 * o.decel) - v * o.lag_s, c - o.stop_distance, 1e-9);
  // Nearly touching: stop.
  const Pose2 close{2.3, 0.0, M_PI};
  EXPECT_EQ(s.guard.limitReverse(-0.5, s.guard.rearClearance(close, 1.0)), 0.0);
}

TEST(BlindZoneGuard, APedestrianTrackedNowIsInViewOneNotSeenForAWhileIsOut) {
  // Seen until t = 1.0 s, 3 m ahead: near the car either way; out of view only once not seen for longer
  // than min_age_s (the runner's reverse gate asks for those: someone who may now be behind the car).
  Seen s(Vec2(3.0, 0.0));
  EXPECT_EQ(s.guard.rememberedOutOfViewWithin(Pose2{}, 10.0, 1.0, -1e9), 1);  // near the car
  EXPECT_EQ(s.guard.rememberedOutOfViewWithin(Pose2{}, 10.0, 1.0, 0.5), 0);   // tracked in the field now
  EXPECT_EQ(s.guard.rememberedOutOfViewWithin(Pose2{}, 10.0, 1.2, 0.5), 0);   // a missed scan or two
  EXPECT_EQ(s.guard.rememberedOutOfViewWithin(Pose2{}, 10.0, 2.0, 0.5), 1);   // not seen for 1 s
  EXPECT_EQ(s.guard.rememberedOutOfViewWithin(Pose2{20.0, 0.0, 0.0}, 10.0, 2.0, 0.5), 0);  // far from the car
}

TEST(BlindZoneGuard, IgnoresPedestriansOutsideTheCorridorAndAhead) {
  Seen side(Vec2(3.0, 2.5));  // 2.5 m to the side: outside 0.6 + 0.2 + 0.3
  EXPECT_EQ(side.guard.rearClearance(Pose2{0.0, 0.0, M_PI}, 1.0), BlindZoneGuard::kFree);
  Seen ahead(Vec2(3.0, 0.0));
  EXPECT_EQ(ahead.guard.rearClearance(Pose2{}, 1.0), BlindZoneGuard::kFree);  // in front, not behind
}

TEST(BlindZoneGuard, ForgetsOldSightingsAndCanBeDisabled) {
  Seen s(Vec2(3.0, 0.0));
  MovingObstacleTracker empty;
  s.guard.observe(empty, 1.0 + s.guard.options().memory_s + 0.1);
  EXPECT_EQ(s.guard.remembered(), 0);
  BlindZoneOptions off;
  off.enabled = false;
  BlindZoneGuard g(off, -0.5, 0.6);
  EXPECT_EQ(g.limitReverse(-1.0, 0.0), -1.0);
}

TEST(BlindZoneGuard, StaticMapBehindTheCar) {
  // 20 m x 10 m field at 0.1 m, a wall x <= 1 m (distance = x - 1 for x > 1).
  DistanceField f;
  f.geometry.origin = Vec2(0.0, -5.0);
  f.geometry.resolution = 0.1;
  f.geometry.width = 200;
  f.geometry.height = 100;
  f.dist.resize(200 * 100);
  for (int r = 0; r < 100; ++r)
    for (int c = 0; c < 200; ++c) f.dist[static_cast<std::size_t>(r * 200 + c)] = static_cast<float>(std::max(0.0, (c + 0.5) * 0.1 - 1.0));
  BlindZoneGuard g(BlindZoneOptions{}, -0.5, 0.6);
  // R at x = 4 heading +x: the rear bumper at 3.5, the wall 2.5 m behind it.
  EXPECT_NEAR(g.rearStaticClearance(Pose2{4.0, 0.0, 0.0}, f), 2.5, 0.06);
  // Heading -x: the wall is ahead, behind is free (beyond static_range_m).
  EXPECT_EQ(g.rearStaticClearance(Pose2{4.0, 0.0, M_PI}, f), BlindZoneGuard::kFree);
  // 5 cm from the wall: stop, with the smaller static stop distance.
  EXPECT_EQ(g.limitReverse(-0.3, g.rearStaticClearance(Pose2{1.55, 0.0, 0.0}, f), g.options().static_stop_distance), 0.0);
}

}  // namespace
}  // namespace bisnav
