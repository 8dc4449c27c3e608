// Seen-free memory: space the laser saw empty recently is free to reverse into; stale or unseen space
// is not; a return bounds the free depth.
#include "navigation/avoidance/seen_free_memory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/test_scans.hpp"

namespace bisnav {
namespace {

// 361 beams over 180 deg, all without a return, except a wall at x = wall_x (laser = vehicle frame).
LaserScan scanAt(double stamp, double wall_x = 1e9) {
  LaserScan s = test::emptyScan(stamp);
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double c = std::cos(s.angle(i));
    if (c > 1e-6 && wall_x / c < 40.0) s.ranges[i] = static_cast<float>(wall_x / c);
  }
  return s;
}

constexpr double kRear = -0.35, kHalf = 0.6;

TEST(SeenFreeMemory, ReversingIntoSpaceSeenFreeRecentlyOnly) {
  SeenFreeMemory m;
  EXPECT_EQ(m.rearSeenFreeDepth(Pose2{}, kRear, kHalf, 0.0), 0.0);  // nothing seen yet
  m.observe(scanAt(1.0), Pose2{}, Pose2{});                        // looking east from the origin
  // Turned around in place (heading pi): the space behind is what the laser saw east of the origin,
  // but the rear bumper (x = -0.35 behind R) is east of R now: cells from x = 0.35 on eastwards.
  const Pose2 turned{0.0, 0.0, M_PI};
  EXPECT_NEAR(m.rearSeenFreeDepth(turned, kRear, kHalf, 1.5), m.options().max_depth, 1e-9);
  EXPECT_EQ(m.rearSeenFreeDepth(turned, kRear, kHalf, 1.0 + m.options().max_age_s + 0.1), 0.0);  // stale
  // Facing east, the space behind (west) was never seen.
  EXPECT_EQ(m.rearSeenFreeDepth(Pose2{}, kRear, kHalf, 1.5), 0.0);
}

TEST(SeenFreeMemory, AReturnBoundsTheFreeDepth) {
  SeenFreeMemory m;
  m.observe(scanAt(1.0, 2.5), Pose2{}, Pose2{});  // a wall 2.5 m east of the laser
  const double d = m.rearSeenFreeDepth(Pose2{0.0, 0.0, M_PI}, kRear, kHalf, 1.2);
  // Rear bumper at x = 0.35, marked free up to 2.5 - hit_margin = 2.2 (cell-quantised).
  EXPECT_GT(d, 1.3);
  EXPECT_LT(d, 2.2 - 0.35 + 0.01);
  SeenFreeOptions off;
  off.enabled = false;
  EXPECT_GE(SeenFreeMemory(off).rearSeenFreeDepth(Pose2{}, kRear, kHalf, 0.0), 1e8);
}

}  // namespace
}  // namespace bisnav
