// Speed profile (speed_profile.hpp): a moving start (a replan while driving, issue 6 Deliver 5) begins at
// the car's speed with zero acceleration and keeps every limit; a start at rest, or against the first
// leg's direction, begins at rest as before.
#include "navigation/planning/speed_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/unit/test_vehicle.hpp"

namespace bisnav {
namespace {

// A straight flat path along x (H), length len, spacing 0.05 m.
std::vector<FlatPoint> straight(double len, int dir = 1) {
  std::vector<FlatPoint> p;
  for (int i = 0; i * 0.05 <= len + 1e-9; ++i) {
    FlatPoint f;
    f.p = Vec2(dir * i * 0.05, 0.0);
    f.s = i * 0.05;
    f.dir = dir;
    p.push_back(f);
  }
  return p;
}

double alongAccel(const TrajectorySample& s) { return s.ddy.dot(Vec2(std::cos(s.tau), std::sin(s.tau))); }

void expectWithinLimits(const Trajectory& tr, const VehicleLimits& l) {
  for (std::size_t i = 1; i < tr.samples.size(); ++i) {
    const TrajectorySample &p = tr.samples[i - 1], &s = tr.samples[i];
    EXPECT_LE(std::abs(alongAccel(s)), l.a_max * 1.001) << i;
    EXPECT_LE(std::abs(alongAccel(s) - alongAccel(p)) / (s.t - p.t), l.j_max * 1.05) << i;
    EXPECT_LE(std::abs(s.state.v - p.state.v), l.a_max * (s.t - p.t) * 1.01) << i;  // no speed step
  }
}

TEST(SpeedProfile, AMovingStartBeginsAtTheCarsSpeed) {
  const auto m = test::cycab();
  const VehicleLimits& l = m->params().limits;
  const auto path = straight(20.0);
  for (double v0 : {0.5, 1.0, 1.5}) {
    auto tr = timeParameterise(path, *m, speedLimitsFrom(l), 0.05, v0);
    ASSERT_TRUE(tr.ok());
    const auto& smp = tr.value().samples;
    EXPECT_NEAR(smp.front().state.v, v0, 0.01 * v0) << v0;
    EXPECT_NEAR(alongAccel(smp.front()), 0.0, 0.02) << v0;
    EXPECT_NEAR(smp.back().state.v, 0.0, 1e-6);
    EXPECT_NEAR(smp.back().s, 20.0, 1e-6);
    expectWithinLimits(tr.value(), l);
  }
}

TEST(SpeedProfile, AtRestOrAgainstTheFirstLegStartsAtRest) {
  const auto m = test::cycab();
  const VehicleLimits& l = m->params().limits;
  for (double v0 : {0.0, -1.0}) {
    auto tr = timeParameterise(straight(20.0), *m, speedLimitsFrom(l), 0.05, v0);
    ASSERT_TRUE(tr.ok());
    EXPECT_NEAR(tr.value().samples.front().state.v, 0.0, 1e-9) << v0;
    expectWithinLimits(tr.value(), l);
  }
  // Reverse first leg, car reversing: starts moving backwards.
  auto tr = timeParameterise(straight(10.0, -1), *m, speedLimitsFrom(l), 0.05, -0.6);
  ASSERT_TRUE(tr.ok());
  EXPECT_NEAR(tr.value().samples.front().state.v, -0.6, 0.01);
  expectWithinLimits(tr.value(), l);
}

TEST(SpeedProfile, AMovingStartFasterThanTheLegAllowsIsCapped) {
  // A leg too short to stop from 1.5 m/s within it at a_max: the start speed is lowered, never a speed
  // the profile cannot brake from, and the limits hold.
  const auto m = test::cycab();
  const VehicleLimits& l = m->params().limits;
  auto tr = timeParameterise(straight(0.8), *m, speedLimitsFrom(l), 0.05, 1.5);
  ASSERT_TRUE(tr.ok());
  EXPECT_LT(tr.value().samples.front().state.v, 1.5);
  EXPECT_NEAR(tr.value().samples.back().state.v, 0.0, 1e-6);
  expectWithinLimits(tr.value(), l);
}

}  // namespace
}  // namespace bisnav

namespace bisnav {
namespace {

TEST(SpeedProfile, SlowAndShortMovingStarts) {
  // A nearly stopped car (blocked: 0.5 mm/s) and short legs: the hold's end falls between two path
  // samples; the profile still starts at v0 and keeps the limits (an earlier version failed every such
  // replan with "limits not met", citr_back seed 10).
  const auto m = test::cycab();
  const VehicleLimits& l = m->params().limits;
  for (double v0 : {0.0005, 0.003, 0.05, 0.3}) {
    for (double len : {0.3, 1.0, 4.0, 20.0}) {
      auto tr = timeParameterise(straight(len), *m, speedLimitsFrom(l), 0.05, v0);
      ASSERT_TRUE(tr.ok()) << v0 << " " << len;
      if (v0 * v0 / (2.0 * l.a_max) + v0 * 2.2 * l.a_max / l.j_max < 0.5 * len) {
        EXPECT_NEAR(tr.value().samples.front().state.v, v0, 0.02 * v0 + 1e-6) << v0 << " " << len;
      }
      expectWithinLimits(tr.value(), l);
    }
  }
}

}  // namespace
}  // namespace bisnav
