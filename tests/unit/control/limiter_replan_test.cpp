// The final command limiter (const limit table; speed-up within a_max / j_max, braking fast, steering
// bound and rate, invalid input -> stop) and the replanning triggers.
#include <gtest/gtest.h>

#include <cmath>

#include "navigation/control/command_limiter.hpp"
#include "navigation/control/replan_monitor.hpp"

namespace bisnav {
namespace {

TEST(CommandLimiter, SpeedUpRespectsAccelAndJerk) {
  CommandLimiter lim;
  const auto& t = lim.table();
  const double dt = 0.05;
  double prev_a = 0.0, max_a = 0.0, max_j = 0.0, v = 0.0, prev_v = 0.0;
  for (int n = 0; n < 200; ++n) {
    const auto out = lim.apply({1.5, 0.0}, dt);
    v = out.command.v;
    const double a = (v - prev_v) / dt;
    max_a = std::max(max_a, std::fabs(a));
    max_j = std::max(max_j, std::fabs(a - prev_a) / dt);
    prev_a = a;
    prev_v = v;
    EXPECT_LE(v, 1.5 + 1e-12);  // no overshoot
  }
  EXPECT_NEAR(v, 1.5, 1e-9);
  EXPECT_LE(max_a, t.a_max + 1e-9);
  EXPECT_LE(max_j, t.j_max + 1e-6);
}

TEST(CommandLimiter, BrakingIsFastAndBounded) {
  CommandLimiter lim;
  lim.reset(1.5, 0.0);
  const double dt = 0.05;
  double t_stop = -1.0, prev = 1.5;
  for (int n = 1; n <= 100; ++n) {
    const auto out = lim.apply(Command::stop(), dt);
    EXPECT_LE((prev - out.command.v) / dt, lim.table().a_brake_max + 1e-9);
    prev = out.command.v;
    if (out.command.v == 0.0 && t_stop < 0.0) t_stop = n * dt;
  }
  ASSERT_GT(t_stop, 0.0);
  EXPECT_LT(t_stop, 1.5 / lim.table().a_brake_max + 0.5);
}

TEST(CommandLimiter, ClampsSpeedSteeringAndRate) {
  CommandLimiter lim;
  for (int n = 0; n < 400; ++n) lim.apply({9.0, 1.0}, 0.05);
  const auto out = lim.apply({9.0, 1.0}, 0.05);
  EXPECT_DOUBLE_EQ(out.command.v, lim.table().v_max);
  EXPECT_DOUBLE_EQ(out.command.phi, lim.table().phi_max);
  EXPECT_TRUE(out.flags & kLimitSpeed);
  EXPECT_TRUE(out.flags & kLimitSteer);
  const auto r = lim.apply({2.0, -0.35}, 0.05);
  EXPECT_NEAR(r.command.phi, 0.35 - 0.6 * 0.05, 1e-12);
  EXPECT_TRUE(r.flags & kLimitSteerRate);
}

TEST(CommandLimiter, DirectionChangeStopsFirst) {
  CommandLimiter lim;
  lim.reset(0.5, 0.0);
  bool seen_zero = false;
  for (int n = 0; n < 200; ++n) {
    const auto out = lim.apply({-0.5, 0.0}, 0.05);
    if (out.command.v == 0.0) seen_zero = true;
    if (out.command.v < 0.0) {
      EXPECT_TRUE(seen_zero);
    }
  }
  EXPECT_NEAR(lim.last().v, -0.5, 1e-9);
}

TEST(CommandLimiter, ARisingTargetDuringABrakeNeverReversesTheCommand) {
  // Session 7: braking to a stop from 0.06 m/s, the target rises to 0.3 m/s two ticks later while the
  // ramp still decelerates (its acceleration memory about -0.6 m/s^2): the former ramp kept falling at
  // j_max and commanded -0.018 m/s (a reverse command for a forward target). It must stop at 0.
  CommandLimiter lim;
  lim.reset(0.06, 0.0);
  lim.apply(Command::stop(), 0.05);
  lim.apply(Command::stop(), 0.05);
  for (int n = 0; n < 40; ++n) {
    const auto out = lim.apply({0.3, 0.0}, 0.05);
    EXPECT_GE(out.command.v, 0.0) << "tick " << n;
  }
  EXPECT_NEAR(lim.last().v, 0.3, 1e-9);
  // And mirrored in reverse.
  lim.reset(-0.06, 0.0);
  lim.apply(Command::stop(), 0.05);
  lim.apply(Command::stop(), 0.05);
  for (int n = 0; n < 40; ++n) EXPECT_LE(lim.apply({-0.3, 0.0}, 0.05).command.v, 0.0) << "tick " << n;
}

TEST(CommandLimiter, NonFiniteInputMeansStop) {
  CommandLimiter lim;
  lim.reset(1.0, 0.1);
  auto out = lim.apply({std::nan(""), 0.0}, 0.05);
  EXPECT_TRUE(out.flags & kLimitInvalidInput);
  EXPECT_LT(out.command.v, 1.0);
  for (int n = 0; n < 40; ++n) out = lim.apply({INFINITY, 0.0}, 0.05);
  EXPECT_EQ(out.command.v, 0.0);
  EXPECT_NEAR(out.command.phi, 0.1, 1e-12);
}

TEST(CommandLimiter, TableFromVehicleLimits) {
  VehicleLimits l;
  l.v_max = 1.2;
  l.a_max = 0.5;
  const auto t = limitTableFrom(l);
  EXPECT_EQ(t.v_max, 1.2);
  EXPECT_EQ(t.a_max, 0.5);
  EXPECT_GE(t.a_brake_max, 1.5);
  static_assert(kCycabCommandLimits.v_max == 2.0);
}

TEST(CommandLimiter, ACommandWithinTheLimitsPassesUnchanged) {
  // A smooth speed-up (jerk 1 m/s^3 to 0.4 m/s^2, the planner's half limits) must not lag: the flat
  // law's compensator is re-synchronised whenever the applied speed differs from its command.
  CommandLimiter lim;
  const double dt = 0.05;
  double v = 0.0, a = 0.0;
  for (int n = 0; n < 60; ++n) {  // v stays below 1.5 (a ramp of 0.4 m/s^2 throughout)
    a = std::min(0.4, a + 1.0 * dt);
    v = std::min(1.5, v + a * dt);
    const auto out = lim.apply({v, 0.1 * std::sin(0.05 * n)}, dt);
    EXPECT_DOUBLE_EQ(out.command.v, v) << n;
    EXPECT_EQ(out.flags & (kLimitAccel | kLimitJerk | kLimitBrake), 0) << n;
  }
  // A step beyond the limits is still shaped.
  const auto out = lim.apply({0.0, 0.0}, dt);
  EXPECT_GT(out.command.v, 0.9);
  EXPECT_NE(out.flags & (kLimitBrake | kLimitJerk), 0);
}

TEST(ReplanMonitor, BlockedTriggersAfterTimeoutThenCoolsDown) {
  ReplanMonitor mon;
  int n_trig = -1;
  for (int n = 0; n < 200; ++n) {
    if (mon.update({0.0, 0.0, 1.0, 0.2}, 0.05) == ReplanReason::kBlocked && n_trig < 0) n_trig = n;
  }
  EXPECT_GE(n_trig, 100);  // > 5 s
  EXPECT_LE(n_trig, 102);
  // Moving (not blocked): nothing.
  ReplanMonitor m2;
  for (int n = 0; n < 400; ++n) EXPECT_EQ(m2.update({0.0, 0.5, 1.0, 0.2}, 0.05), ReplanReason::kNone);
}

TEST(ReplanMonitor, BlockedAmongPeopleWaitsLongerBeforeAReplan) {
  // Held still with pedestrians tracked around the car: blocked_people_timeout_s (15 s), not 5 s.
  ReplanMonitor mon;
  int n_trig = -1;
  for (int n = 0; n < 400 && n_trig < 0; ++n)
    if (mon.update({0.0, 0.0, 1.0, 0.2, false, true}, 0.05) == ReplanReason::kBlocked) n_trig = n;
  EXPECT_GE(n_trig, 298);  // 15 s of 0.05 s ticks
  EXPECT_LE(n_trig, 302);
  // The people leave after 6 s held: the 5 s timeout applies again at once.
  ReplanMonitor m2;
  int fired = -1;
  for (int n = 0; n < 400 && fired < 0; ++n)
    if (m2.update({0.0, 0.0, 1.0, 0.2, false, n < 120}, 0.05) == ReplanReason::kBlocked) fired = n;
  EXPECT_GE(fired, 119);
  EXPECT_LE(fired, 121);
}

TEST(ReplanMonitor, FrozenAndDeviation) {
  ReplanMonitor mon;
  EXPECT_EQ(mon.update({9.0, 0.5, 1.0, 0.2}, 0.05), ReplanReason::kFrozenTooLong);
  EXPECT_EQ(mon.update({9.0, 0.5, 1.0, 0.2}, 0.05), ReplanReason::kNone);  // cooldown
  ReplanMonitor m2;
  EXPECT_EQ(m2.update({0.0, 0.5, 1.0, 3.5}, 0.05), ReplanReason::kDeviation);
  EXPECT_EQ(replanReasonName(ReplanReason::kBlocked), "blocked");
  ReplanMonitor m3;
  int fired = -1;
  for (int n = 0; n < 100 && fired < 0; ++n)
    if (m3.update({0.0, 0.0, 0.0, 1.5, true}, 0.05) == ReplanReason::kEndNotReached) fired = n;
  EXPECT_NEAR(fired, 40, 1);
}

}  // namespace
}  // namespace bisnav
