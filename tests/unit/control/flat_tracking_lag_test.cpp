// Session 5 (issue 6, static tracking): the flat law + selector closed loop with the SIMULATED actuator
// lags of the exec scenarios (first-order speed servo 0.3 s, steering servo 0.1 s, steering rate
// 0.6 rad/s), on references whose failure modes were found in exec_static logs:
//  * a cusp after which the plan turns the wheels while the car is still crawling (low-speed steering
//    follows phi*, FlatLawOptions::steer_follow_gain);
//  * a car held back by an external speed cap (the avoidance reacting to a parked car) on a curve
//    (flat-mode time control with a time-scaled reference, SelectorOptions::flat_time_control_*).
// Each test also runs the former behaviour and requires it to be clearly worse, so the test fails
// if the fix is removed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "navigation/control/control_law_selector.hpp"
#include "navigation/control/flat_control_law.hpp"
#include "navigation/control/trajectory_reference.hpp"
#include "tests/unit/control/control_test_util.hpp"

namespace bisnav {
namespace {

// First-order servos on the speed and the steering (as drivers/sim with actuators {speed_tau, steer_tau}),
// the steering rate bounded like the vehicle's.
struct LaggedCar {
  VehicleState s;
  double speed_tau = 0.3, steer_tau = 0.1, phi_rate_max = 0.6;
  void step(const VehicleModel& m, const Command& c, double dt) {
    const double v = s.v + (c.v - s.v) * (1.0 - std::exp(-dt / speed_tau));
    double phi_dot = (c.phi - s.phi) / steer_tau;
    phi_dot = std::clamp(phi_dot, -phi_rate_max, phi_rate_max);
    s = m.step(s, v, phi_dot, dt);
    s.v = v;
  }
};

// A cusp at x = 3 reached on an arc of curvature kappa_e (y = kappa_e/2 (x - 3)^2), crawling as the
// planner's profile does around a cusp (x(t) = 3 - 0.05 (t - 6)^2: |v| < 0.25 m/s for 2.5 s on each side),
// then reverse on a branch whose curvature swings from +kappa_e (continuous at the cusp) to -kappa_e
// within ~d0: y = g(d), d = 3 - x, g'' = kappa_e (2 exp(-d/d0) - 1). So the plan turns the wheels from
// +phi to -phi while the car crawls (exec_static seed 3, t = 79.9-81.9 s: phi* +0.27 -> -0.28 rad).
test::FlatLaw cuspIntoACurve(double kappa_e, double d0) {
  auto x = [](double t) { return 3.0 - 0.05 * (t - 6.0) * (t - 6.0); };
  auto dx = [](double t) { return -0.1 * (t - 6.0); };
  auto ddx = [](double) { return -0.1; };
  auto dddx = [](double) { return 0.0; };
  // G(x) and its x-derivatives on either branch.
  auto G = [=](double t, int k) {
    const double xx = x(t);
    if (t <= 6.0) {
      const double u = xx - 3.0;
      return k == 0 ? 0.5 * kappa_e * u * u : k == 1 ? kappa_e * u : k == 2 ? kappa_e : 0.0;
    }
    const double d = 3.0 - xx, e = std::exp(-d / d0);
    if (k == 0) return kappa_e * (2 * d0 * d - 2 * d0 * d0 * (1 - e) - 0.5 * d * d);
    if (k == 1) return -kappa_e * (2 * d0 * (1 - e) - d);
    if (k == 2) return kappa_e * (2 * e - 1);
    return 2 * kappa_e * e / d0;  // d/dx of g''(3 - x)
  };
  test::FlatLaw law;
  law.y = [=](double t) { return Vec2(x(t), G(t, 0)); };
  law.dy = [=](double t) { return Vec2(dx(t), G(t, 1) * dx(t)); };
  law.ddy = [=](double t) { return Vec2(ddx(t), G(t, 2) * dx(t) * dx(t) + G(t, 1) * ddx(t)); };
  law.dddy = [=](double t) {
    const double v = dx(t);
    return Vec2(dddx(t), G(t, 3) * v * v * v + 3 * G(t, 2) * v * ddx(t) + G(t, 1) * dddx(t));
  };
  law.direction = 1;
  return law;
}

struct CuspRun {
  double max_heading_err = 0.0;  // rad, vs the path at the nearest sample, t in [6.5, 12] (reversing)
  double max_lateral_err = 0.0;  // m, distance of H from the reverse branch, t in [6.5, 12]
  double max_steer_gap = 0.0;    // rad, |phi - phi*(t)| while crawling, t in [5, 8.5] (|v*| < 0.25 m/s)
};

CuspRun runCusp(double follow_gain) {
  auto m = test::model(-1.0, 0.35);
  const auto tr = test::sampleTrajectory(*m, cuspIntoACurve(0.4, 0.1), 12.0, 0.05,
                                         [](double t) { return t > 6.0 + 1e-9 ? -1 : 1; });
  FlatLawOptions o;
  o.steer_lead_s = 0.1;
  o.max_v_lead = 0.3;
  o.steer_follow_gain = follow_gain;
  FlatControlLaw law(m, o);
  LaggedCar car;
  car.speed_tau = 0.05;  // isolate the steering: with the 0.3 s servo the car overshoots the cusp by ~0.1 m
                         // and both laws are dominated by that (the speed lead is the remedy, speed_lead_s)
  car.s = tr.samples.front().state;  // on the reference at 0.6 m/s
  law.reset(car.s);
  CuspRun r;
  const double dt = 0.05;
  for (int n = 0; n * dt < 12.0; ++n) {
    const double t = n * dt;
    const TrajectorySample ref = sampleAt(tr, t);
    const auto out = law.update(car.s, FlatReference::fromSample(ref), dt);
    car.step(*m, out.command, dt);
    if (t >= 5.0 && t <= 8.5) r.max_steer_gap = std::max(r.max_steer_gap, std::fabs(car.s.phi - sampleAt(tr, t + dt).state.phi));
    if (t + dt < 6.5) continue;
    // Geometric errors w.r.t. the reverse branch (nearest sample; the speed servo's longitudinal lag
    // is not a path error): distance of H from the path and heading against the path's there.
    const Vec2 h = m->flatPoint(car.s);
    const int i = nearestSample(tr, h, 6.05, 12.0);
    const TrajectorySample& near = tr.samples[static_cast<std::size_t>(i)];
    const Vec2 tan = near.dy.normalized(), nor(-tan.y(), tan.x());
    r.max_lateral_err = std::max(r.max_lateral_err, std::fabs((h - near.y).dot(nor)));
    r.max_heading_err = std::max(r.max_heading_err, std::fabs(angleDiff(car.s.theta, near.state.theta)));
  }
  return r;
}

TEST(FlatTrackingLag, CuspIntoACurveFollowsThePlannedSteering) {
  const CuspRun fixed = runCusp(2.0), former = runCusp(0.0);
  // Measured (Release): fixed: steering gap 0.11 rad, heading 2.7°, lateral 0.024 m. Former: the wheels
  // stay at the arrival steering (+0.32 rad) while the plan swings to -0.14 rad (gap 0.37 rad), then
  // the 1/v^2 feedback slams them to -0.30 rad (past phi* = -0.22), heading 3.4°. Honest note: the
  // former's LATERAL error is smaller here (0.013 m): following phi*(t) while the car is a few cm
  // off the reference in a high-sharpness zone costs some lateral error; on exec_static seeds 1-6 the
  // geometric lateral rms improved (3.2 -> 2.7 cm) with the heading (2.1° -> 1.6°).
  EXPECT_LT(fixed.max_steer_gap, 0.15);
  EXPECT_GT(former.max_steer_gap, 0.3) << "former behaviour no longer worse?";
  EXPECT_LT(fixed.max_heading_err, 0.055) << "deg " << fixed.max_heading_err * 57.2958;
  EXPECT_LT(fixed.max_heading_err, former.max_heading_err);
  EXPECT_LT(fixed.max_lateral_err, 0.03);
}

struct HeldBackRun {
  bool stayed_flat = true;
  double max_lateral_err = 0.0;  // m, distance of H from the reference CIRCLE (geometric, any tau)
  double max_dx = 0.0;           // m, longitudinal lag behind H*(tau)
};

// Circle of radius 4 m at 1 m/s (phi* ~ 0.15 rad); between t = 5 s and 8 s an external cap (the
// avoidance's stand-in) holds the commanded speed at <= 0.3 m/s, then releases it.
HeldBackRun runHeldBack(double flat_lag) {
  auto m = test::model(-1.0, 0.35);
  const double radius = 4.0;
  const auto tr = test::sampleTrajectory(*m, test::circle(radius, 1.0), 40.0, 0.05);
  SelectorOptions so;
  so.flat_time_control_lag = flat_lag;
  ControlLawSelector sel(so);
  sel.start();
  FlatLawOptions o;
  o.steer_lead_s = 0.1;
  o.max_v_lead = 0.3;
  FlatControlLaw law(m, o);
  LaggedCar car;
  car.s = tr.samples.front().state;
  HeldBackRun r;
  const double dt = 0.05;
  for (int n = 0; n * dt < 20.0; ++n) {
    const double t = n * dt;
    const SelectorOutput out = sel.update(*m, tr, car.s, dt);
    if (out.mode != ControlMode::kFlat) {
      r.stayed_flat = false;
      break;
    }
    if (out.reinit_flat) law.reset(car.s);
    Command c = law.update(car.s, FlatReference::fromSample(out.reference), dt).command;
    if (t >= 5.0 && t < 8.0) c.v = std::min(c.v, 0.3);
    car.step(*m, c, dt);
    const Vec2 h = m->flatPoint(car.s);
    r.max_lateral_err = std::max(r.max_lateral_err, std::fabs((h - Vec2(0.0, radius)).norm() - radius));
    r.max_dx = std::max(r.max_dx, out.errors.dx);
  }
  return r;
}

TEST(FlatTrackingLag, HeldBackCarStaysInFlatModeAndOnThePath) {
  const HeldBackRun fixed = runHeldBack(SelectorOptions{}.flat_time_control_lag), former = runHeldBack(0.0);
  // Fixed: the reference waits (dx <= dead + lag = 0.5 m; measured 0.38 m), the car stays in flat mode.
  // Former: the reference runs away (dx 0.98 m at t = 8 s) and the selector leaves flat (then the TTB).
  // Known weakness (measured 0.065 m): after the release the lag recovers slowly (dx 0.38 -> 0.24 m in
  // 5 s: the time-scaled reference speeds up as dx shrinks) and the car cuts the R = 4 m curve by up to
  // 6.5 cm (the former law had 0.021 m up to the moment it left flat). Not scaling the derivatives
  // (only slowing tau) was tried: 0.26 m.
  EXPECT_TRUE(fixed.stayed_flat);
  EXPECT_LT(fixed.max_dx, 0.5);
  EXPECT_LT(fixed.max_lateral_err, 0.08);
  EXPECT_FALSE(former.stayed_flat) << "former behaviour stayed flat: max dx " << former.max_dx;
  EXPECT_GT(former.max_dx, 0.95);
}

// Session 5b: a stop on a tight arc with the 0.3 s speed servo (exec_static with the static relief of
// 8 m, seeds 5/6/19 at the cusp of t = 70-72 s / 95-99 s: the reference brakes from 0.75 m/s to 0 in
// ~2 s on an arc of kappa 0.34-0.6 1/m; the car, a first-order servo behind the command, ends tau v0 =
// 0.3 x 0.75 = 0.22 m past the cusp (measured 0.20 m) and waits there for the reverse with a 8-9°
// heading error, time-indexed: 40-58 % of the run's heading^2). The speed lead (command v_F from
// v_H + speed_lead_s a: the inverse of the identified first-order servo) removes the overshoot.
// Arc of radius r at arc length s(t): v0 until t1, smoothstep brake to 0 over brake_s, then standing.
test::FlatLaw stopOnAnArc(double r, double v0, double t1, double brake_s) {
  auto sd = [=](double t, int k) {  // k-th time derivative of the arc length
    const double u = std::clamp((t - t1) / brake_s, 0.0, 1.0);
    if (k == 0) return t < t1 ? v0 * t : v0 * t1 + v0 * brake_s * (u - u * u * u + 0.5 * u * u * u * u);
    if (t < t1 || t > t1 + brake_s) return k == 1 && t < t1 ? v0 : 0.0;
    if (k == 1) return v0 * (1.0 - 3.0 * u * u + 2.0 * u * u * u);
    if (k == 2) return -v0 / brake_s * (6.0 * u - 6.0 * u * u);
    return -v0 / (brake_s * brake_s) * (6.0 - 12.0 * u);
  };
  auto T = [=](double t) { const double a = sd(t, 0) / r; return Vec2(std::cos(a), std::sin(a)); };
  auto N = [=](double t) { const Vec2 u = T(t); return Vec2(-u.y(), u.x()); };
  test::FlatLaw law;
  law.y = [=](double t) { const double a = sd(t, 0) / r; return Vec2(r * std::sin(a), r * (1 - std::cos(a))); };
  law.dy = [=](double t) { return Vec2(sd(t, 1) * T(t)); };
  law.ddy = [=](double t) { const double v = sd(t, 1); return Vec2(sd(t, 2) * T(t) + v * v / r * N(t)); };
  law.dddy = [=](double t) {
    const double v = sd(t, 1), a = sd(t, 2);
    return Vec2((sd(t, 3) - v * v * v / (r * r)) * T(t) + 3.0 * v * a / r * N(t));
  };
  law.direction = 1;
  return law;
}

struct StopRun {
  double overshoot = 0.0;        // m, max arc length of H past the stop point (t >= t1)
  double max_heading_err = 0.0;  // rad, |theta - theta*(t)| while standing (time-indexed, as the metric)
  double heading_rms = 0.0;      // rad, time-indexed over the whole run
};

StopRun runStopOnAnArc(double speed_lead_s) {
  auto m = test::model(-1.0, 0.35);
  const double r = 2.0, v0 = 0.75, t1 = 3.0, brake = 2.0, dur = 9.0;
  const auto tr = test::sampleTrajectory(*m, stopOnAnArc(r, v0, t1, brake), dur, 0.05);
  const double s_stop = v0 * t1 + 0.5 * v0 * brake;
  FlatLawOptions o;
  o.steer_lead_s = 0.1;
  o.max_v_lead = 0.3;
  o.speed_lead_s = speed_lead_s;
  FlatControlLaw law(m, o);
  LaggedCar car;  // speed servo 0.3 s, as the scenarios
  car.s = tr.samples.front().state;
  law.reset(car.s);
  StopRun run;
  double ss = 0.0;
  int n_ss = 0;
  const double dt = 0.05;
  for (int n = 0; n * dt < dur; ++n) {
    const double t = n * dt;
    const auto out = law.update(car.s, FlatReference::fromSample(sampleAt(tr, t)), dt);
    car.step(*m, out.command, dt);
    const Vec2 h = m->flatPoint(car.s);
    const double s_car = r * std::atan2(h.x(), r - h.y());
    if (t >= t1) run.overshoot = std::max(run.overshoot, s_car - s_stop);
    const double he = angleDiff(car.s.theta, sampleAt(tr, t + dt).state.theta);
    if (t + dt >= t1 + brake + 0.5) run.max_heading_err = std::max(run.max_heading_err, std::fabs(he));
    ss += he * he;
    ++n_ss;
  }
  run.heading_rms = std::sqrt(ss / n_ss);
  return run;
}

TEST(FlatTrackingLag, StopOnATightArcWithTheSpeedServoLag) {
  const StopRun lead = runStopOnAnArc(0.3), former = runStopOnAnArc(0.0);
  // Measured (Release): with the lead 0.3 s overshoot 0.002 m, heading while standing 0.46°, rms 0.29°;
  // former (no speed lead, the exec default): overshoot 0.200 m (the sim logs: 0.20 m), standing
  // heading 7.1°, rms 4.0°.
  EXPECT_LT(lead.overshoot, 0.05) << "lead " << lead.overshoot << " former " << former.overshoot;
  EXPECT_GT(former.overshoot, 0.12) << "former behaviour no longer worse?";
  EXPECT_LT(lead.max_heading_err, 0.03) << "deg " << lead.max_heading_err * 57.2958 << " former deg "
                                        << former.max_heading_err * 57.2958;
  EXPECT_GT(former.max_heading_err, 2.0 * lead.max_heading_err);
  EXPECT_LT(lead.heading_rms, former.heading_rms);
}

// The time-scaled reference of the flat mode: derivatives of y*(tau(t)) with tau' = rate.
TEST(FlatTrackingLag, FlatModeReferenceIsTimeScaled) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::circle(5.0, 1.0), 30.0, 0.05);
  ControlLawSelector sel;
  sel.start();
  // Car 0.35 m behind H*(0) on the circle's tangent, standing.
  const VehicleState car = test::stateAtFlat(*m, tr.samples.front().y - Vec2(0.35, 0.0), 0.0, 0.0, 0.0);
  const SelectorOutput out = sel.update(*m, tr, car, 0.05);
  ASSERT_EQ(out.mode, ControlMode::kFlat);
  const SelectorOptions d;  // defaults: dead 0.1 m, lag 0.4 m
  const double expect_rate = std::clamp(1.0 - (out.errors.dx - d.flat_time_control_dead) / d.flat_time_control_lag, 0.0, 1.0);
  EXPECT_NEAR(out.tau_rate, expect_rate, 1e-12);
  EXPECT_LT(out.tau_rate, 1.0);
  EXPECT_GT(out.tau_rate, 0.0);
  const TrajectorySample raw = sampleAt(tr, 0.0);
  EXPECT_NEAR((out.reference.dy - expect_rate * raw.dy).norm(), 0.0, 1e-12);
  EXPECT_NEAR((out.reference.ddy - expect_rate * expect_rate * raw.ddy).norm(), 0.0, 1e-12);
  EXPECT_NEAR((out.reference.dddy - std::pow(expect_rate, 3) * raw.dddy).norm(), 0.0, 1e-12);
  EXPECT_NEAR(out.reference.state.v, expect_rate * raw.state.v, 1e-12);
  EXPECT_NEAR((out.reference.y - raw.y).norm(), 0.0, 1e-12);  // position untouched
  EXPECT_NEAR(out.tau, expect_rate * 0.05, 1e-12);
}

}  // namespace
}  // namespace bisnav
