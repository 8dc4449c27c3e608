// The command limiter's servo guard (command_limiter.hpp, session 6): the REAL speed of a car behind a
// first-order speed servo (lag tau, acceleration saturated at a_max, as drivers/sim) keeps its speed-up
// acceleration and jerk within the vehicle's a_max / j_max after a stop-and-go, braking is never
// delayed, and a command the servo can follow within the limits passes unchanged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "navigation/control/command_limiter.hpp"

namespace bisnav {
namespace {

constexpr double kDt = 0.05;

// The drive: first-order lag towards the command in 10 ms sub-steps (exact exponential per sub-step),
// |dv/dt| <= a_max in both directions. Written independently of the limiter's model.
struct ServoCar {
  double v = 0.0, tau = 0.3, a_max = 0.8;
  void step(double cmd, double dt) {
    const int n = 5;
    const double h = dt / n;
    for (int i = 0; i < n; ++i) v += std::clamp((cmd - v) * (1.0 - std::exp(-h / tau)), -a_max * h, a_max * h);
  }
};

// Finite differences of the true speed per control period (as server/runtime/exec_metrics.cpp), split
// as its burst rule: a sample raising a speed-up (a v > 0, j v > 0) is held to j_max.
struct TrueMotion {
  bool have_v = false, have_a = false;
  double v_prev = 0.0, a_prev = 0.0, speedup_a = 0.0, burst_j = 0.0, max_abs_j = 0.0;
  void add(double v) {
    if (have_v) {
      const double a = (v - v_prev) / kDt;
      if (a * v > 0.0) speedup_a = std::max(speedup_a, std::fabs(a));
      if (have_a) {
        const double j = (a - a_prev) / kDt;
        max_abs_j = std::max(max_abs_j, std::fabs(j));
        if (a * v > 0.0 && j * v > 0.0) burst_j = std::max(burst_j, std::fabs(j));
      }
      a_prev = a;
      have_a = true;
    }
    v_prev = v;
    have_v = true;
  }
};

// The avoidance's stop-and-go: cruising at v0, the desired speed falls to 0 for hold_s (the stop band),
// then back to v1. Returns the true motion from the start of the stop.
TrueMotion stopAndGo(const SpeedServoModel& servo, double v0, double hold_s, double v1, double seconds) {
  CommandLimiter lim(kCycabCommandLimits, servo);
  ServoCar car;
  car.v = v0;
  lim.reset(v0, 0.0);
  TrueMotion m;
  const int n = static_cast<int>(seconds / kDt);
  for (int k = 0; k < n; ++k) {
    const double t = k * kDt;
    const double desired = t < hold_s ? 0.0 : v1;
    const LimitedCommand c = lim.apply({desired, 0.0}, kDt, car.v);
    car.step(c.command.v, kDt);
    m.add(car.v);
  }
  return m;
}

TEST(CommandLimiterServo, ReleaseAfterAStopKeepsTheTrueJerkWithinJmax) {
  const auto& t = kCycabCommandLimits;
  // 1.0 m/s, stop command for 0.7 s (the car, braking at its 0.8 m/s^2 saturation, is still at ~0.45 m/s
  // while the command already reached 0), then 1.5 m/s: the uni_examples seed 2 situation at t = 50.6 s.
  for (double hold : {0.4, 0.7, 1.0}) {
    SpeedServoModel on;
    on.tau_s = 0.3;
    const TrueMotion g = stopAndGo(on, 1.0, hold, 1.5, 8.0);
    EXPECT_LE(g.speedup_a, t.a_max * 1.05) << "hold " << hold;
    EXPECT_LE(g.burst_j, t.j_max * 1.05) << "hold " << hold;
    // The former limiter (no servo model) ramps the command from 0 while the car still brakes: the
    // true jerk of the release exceeds j_max. This is the mechanism the guard removes.
    const TrueMotion old = stopAndGo(SpeedServoModel{}, 1.0, hold, 1.5, 8.0);
    EXPECT_GT(old.burst_j, t.j_max * 1.05) << "hold " << hold;
  }
}

// A stop command at cruise speed (the avoidance's cut): returns the true motion, the distance driven
// until the car is slower than 0.05 m/s (the at-fault threshold) and when its true tick-mean deceleration
// first reached 0.7 m/s^2.
struct StopRun {
  TrueMotion m;
  double distance = 0.0, t_decel = -1.0, min_cmd = 1e9, t_slow = -1.0;
  double max_cmd_drop = 0.0;  // m/s^2, the command's own largest slow-down rate
  bool never_above_ramp = true;
};
StopRun stopFrom(const SpeedServoModel& servo, double v0, double a0) {
  CommandLimiter lim(kCycabCommandLimits, servo), ramp_only(kCycabCommandLimits);
  ServoCar car;
  car.v = v0;
  lim.reset(v0, 0.0);
  ramp_only.reset(v0, 0.0);
  // Cruise with a gentle speed-up a0 for 1 s (the limiter's and the servo's memory in steady state).
  double v = v0;
  for (int k = 0; k < 20; ++k) {
    v += a0 * kDt;
    const LimitedCommand c = lim.apply({v + 0.3 * a0, 0.0}, kDt, car.v);
    ramp_only.apply({v + 0.3 * a0, 0.0}, kDt);
    car.step(c.command.v, kDt);
  }
  StopRun r;
  r.m.add(car.v);
  double cmd_prev = lim.apply({v + 0.3 * a0, 0.0}, 0.0).command.v;  // dt 0: the held output
  for (int k = 0; k < 100; ++k) {
    const double before = car.v;
    const LimitedCommand c = lim.apply(Command::stop(), kDt, car.v);
    r.max_cmd_drop = std::max(r.max_cmd_drop, (cmd_prev - c.command.v) / kDt);
    cmd_prev = c.command.v;
    const LimitedCommand o = ramp_only.apply(Command::stop(), kDt);
    if (servo.tau_s <= 0.0) {
      EXPECT_EQ(c.command.v, o.command.v);
    }
    r.never_above_ramp = r.never_above_ramp && c.command.v <= o.command.v + 1e-12;
    r.min_cmd = std::min(r.min_cmd, c.command.v);
    car.step(c.command.v, kDt);
    r.m.add(car.v);
    if (r.t_slow < 0.0) r.distance += 0.5 * (before + car.v) * kDt;
    if (r.t_slow < 0.0 && car.v < 0.05) r.t_slow = (k + 1) * kDt;
    if (r.t_decel < 0.0 && (before - car.v) / kDt >= 0.7) r.t_decel = (k + 1) * kDt;
  }
  return r;
}

TEST(CommandLimiterServo, BrakeOnsetLeadsTheServo) {
  // Session 7: from 1.0 m/s, the former limiter (the guard had no braking part) ramped the COMMAND down
  // at j_brake_max; behind the 0.3 s servo the car's true deceleration reached 0.7 m/s^2 only after 5
  // ticks (0.25 s; citr_front seed 1 t = 76.45 s). The brake lead asks the drive for the deceleration
  // itself at 0.8 j_brake_max: 0.7 m/s^2 within 3-4 ticks, a shorter stop, the true jerk within
  // j_brake_max, the command never above the ramp's, never below 0, never falling faster than a_brake_max.
  const auto& t = kCycabCommandLimits;
  SpeedServoModel on;
  on.tau_s = 0.3;
  for (double a0 : {0.0, 0.15}) {
    const StopRun led = stopFrom(on, 1.0, a0);
    SpeedServoModel off_model;  // the same limiter without its servo model: the ramp alone
    const StopRun ramp = stopFrom(off_model, 1.0, a0);
    ASSERT_GT(led.t_decel, 0.0);
    ASSERT_GT(ramp.t_decel, 0.0);
    std::printf("a0 %.2f: led t_decel %.2f t_slow %.3f dist %.3f drop %.2f | ramp t_decel %.2f t_slow %.3f dist %.3f drop %.2f\n",
                a0, led.t_decel, led.t_slow, led.distance, led.max_cmd_drop, ramp.t_decel, ramp.t_slow, ramp.distance, ramp.max_cmd_drop);
    // Capped at the table's a_brake_max for the command (session 8) the lead still brakes the car at
    // least a tick earlier than the ramp, to a stop at least a tick sooner and 6 cm shorter.
    EXPECT_LE(led.t_decel, ramp.t_decel - kDt + 1e-9) << "a0 " << a0;
    EXPECT_LE(led.t_decel, 0.2 + 1e-9) << "a0 " << a0;
    EXPECT_LT(led.distance, ramp.distance - 0.06) << "a0 " << a0;
    EXPECT_LE(led.t_slow, ramp.t_slow - kDt + 1e-9) << "a0 " << a0;
    EXPECT_TRUE(led.never_above_ramp);
    EXPECT_GE(led.min_cmd, 0.0);
    EXPECT_LE(led.m.max_abs_j, t.j_brake_max * 1.05) << "a0 " << a0;
    // The lead asks the drive for the deceleration, but the COMMAND itself still never falls faster than
    // the table's a_brake_max (the limiter's contract; the server's replan test checks it on telemetry).
    EXPECT_LE(led.max_cmd_drop, t.a_brake_max + 1e-9) << "a0 " << a0;
  }
}

TEST(CommandLimiterServo, ALedBrakeIsReleasedWithinTheBrakingJerk) {
  // The avoidance cuts to 0 for 0.1 s, then lets the car go on at 0.9 m/s (a pedestrian who turned
  // away): the deceleration the lead built up is released at the braking jerk (no 0.8 -> 0 step in one
  // tick), then the speed-up obeys the guard (a_max, j_max).
  const auto& t = kCycabCommandLimits;
  for (double hold : {0.05, 0.1, 0.15, 0.2, 0.3}) {
    SpeedServoModel on;
    on.tau_s = 0.3;
    const TrueMotion g = stopAndGo(on, 1.0, hold, 0.9, 6.0);
    EXPECT_LE(g.max_abs_j, t.j_brake_max * 1.05) << "hold " << hold;
    EXPECT_LE(g.speedup_a, t.a_max * 1.05) << "hold " << hold;
    EXPECT_LE(g.burst_j, t.j_max * 1.05) << "hold " << hold;
  }
}

TEST(CommandLimiterServo, SpeedUpFromRestAndReverseWithinLimits) {
  const auto& t = kCycabCommandLimits;
  for (double target : {1.5, -0.8}) {
    SpeedServoModel on;
    on.tau_s = 0.3;
    CommandLimiter lim(t, on);
    ServoCar car;
    TrueMotion m;
    for (int k = 0; k < 200; ++k) {
      const LimitedCommand c = lim.apply({target, 0.0}, kDt, car.v);
      car.step(c.command.v, kDt);
      m.add(car.v);
    }
    EXPECT_NEAR(car.v, target, 1e-3);
    EXPECT_LE(m.speedup_a, t.a_max * 1.05);
    EXPECT_LE(m.burst_j, t.j_max * 1.05);
  }
}

TEST(CommandLimiterServo, BrakingIsNeverDelayed) {
  // Slowing down (a stop, or a lower target) gives the same commands with and without the guard.
  for (double target : {0.0, 0.4}) {
    SpeedServoModel on;
    on.tau_s = 0.3;
    CommandLimiter with(kCycabCommandLimits, on), without;
    with.reset(1.5, 0.0);
    without.reset(1.5, 0.0);
    ServoCar car;
    car.v = 1.5;
    for (int k = 0; k < 20; ++k) {
      const LimitedCommand a = with.apply({target, 0.0}, kDt, car.v);
      const LimitedCommand b = without.apply({target, 0.0}, kDt);
      EXPECT_LE(a.command.v, b.command.v + 1e-12) << "tick " << k;
      car.step(a.command.v, kDt);
    }
  }
}

TEST(CommandLimiterServo, AFollowableCommandPassesUnchanged) {
  // The flat law's command with its speed lead (v + tau a) on a smooth speed-up, a(t) = A sin^2(pi t / T)
  // (A = 0.4 m/s^2, T = 2 s: jerk <= 0.63 m/s^3, the command's own acceleration and jerk within the
  // table): the servo follows it within the limits, so the guard never touches it.
  SpeedServoModel on;
  on.tau_s = 0.3;
  CommandLimiter lim(kCycabCommandLimits, on);
  ServoCar car;
  const double kPi = 3.14159265358979323846, A = 0.4, T = 2.0;
  double v = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double t = k * kDt;
    const double a = t < T ? A * std::pow(std::sin(kPi * t / T), 2) : 0.0;
    const double cmd = v + on.tau_s * a;
    const LimitedCommand c = lim.apply({cmd, 0.0}, kDt, car.v);
    EXPECT_FALSE(c.flags & kLimitServo) << "t " << t;
    EXPECT_NEAR(c.command.v, cmd, 1e-12) << "t " << t;
    car.step(c.command.v, kDt);
    v += a * kDt;
  }
}

TEST(CommandLimiterServo, PredictionFollowsTheMeasuredSpeed) {
  // A car that brakes harder than the model's saturation (a stronger brake than a_max): the prediction
  // is pulled to the measured speed within a few correction time constants.
  SpeedServoModel on;
  on.tau_s = 0.3;
  on.correction_s = 0.5;
  CommandLimiter lim(kCycabCommandLimits, on);
  lim.reset(1.5, 0.0);
  ServoCar car;
  car.v = 1.5;
  car.a_max = 2.0;
  for (int k = 0; k < 60; ++k) {
    const LimitedCommand c = lim.apply({0.0, 0.0}, kDt, car.v);
    car.step(c.command.v, kDt);
  }
  lim.apply({0.0, 0.0}, kDt, car.v);
  EXPECT_NEAR(lim.predictedSpeed(), car.v, 0.02);
}

}  // namespace
}  // namespace bisnav
