// TTB (tech-notes §4, verify/ttb.py), sequential fusion TTB -> avoidance (fuse_cmp.py), selector
// hysteresis, time control, frozen-nominal release.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "navigation/avoidance/bayesian_avoidance.hpp"
#include "navigation/control/control_law_selector.hpp"
#include "navigation/control/trajectory_reference.hpp"
#include "navigation/control/trajectory_tracking_behaviour.hpp"
#include "tests/unit/control/control_test_util.hpp"

namespace bisnav {
namespace {

TEST(Ttb, UnitVectorOfTechNotes4) {
  TrajectoryTrackingBehaviour ttb;
  const auto out = ttb.fromErrors({0.2, -0.1, 0.05}, 1.0, 0.05);
  EXPECT_NEAR(out.command.v, 1.082117, 1e-6);
  EXPECT_NEAR(out.command.phi, 0.051568, 1e-6);
  // Diagnosis: every term is reported with its target and tolerance.
  EXPECT_NEAR(out.diagnosis.speed.target, 1.1, 1e-12);
  EXPECT_NEAR(out.diagnosis.speed.tolerance, 0.14, 1e-12);
  EXPECT_GT(out.diagnosis.consistency, 0.0);
  EXPECT_LE(out.diagnosis.consistency, 1.0);
}

TEST(Ttb, OrientationTermFlipsInReverseLateralDoesNot) {
  TrajectoryTrackingBehaviour ttb;
  const auto f = ttb.fromErrors({0.0, 0.0, 0.1}, 1.0, 0.0);
  const auto r = ttb.fromErrors({0.0, 0.0, 0.1}, -1.0, 0.0);
  EXPECT_GT(f.command.phi, 0.0);
  EXPECT_LT(r.command.phi, 0.0);
  const auto lf = ttb.fromErrors({0.0, 0.2, 0.0}, 1.0, 0.0);
  const auto lr = ttb.fromErrors({0.0, 0.2, 0.0}, -1.0, 0.0);
  EXPECT_GT(lf.command.phi, 0.0);
  EXPECT_GT(lr.command.phi, 0.0);
}

// ttb.py closed loop: straight reference, start 0.8 m off with 0.25 rad heading error, steering servo
// as a first-order lag of 0.2 s. Forward and reverse at 0.5 m/s converge.
double ttbClosedLoop(double vr, double t_end) {
  auto m = test::model();
  TrajectoryTrackingBehaviour ttb;
  const auto tr = test::sampleTrajectory(*m, test::straight(vr), 60.0, 0.02);
  VehicleState s = test::stateAtFlat(*m, Vec2(0.0, 0.8), 0.25, 0.0, 0.0);
  const double dt = 0.02;
  double dy = 1e9;
  for (int n = 0; n * dt < t_end; ++n) {
    const auto ref = sampleAt(tr, n * dt);
    const auto out = ttb.compute(*m, s, ref);
    dy = out.diagnosis.errors.dy;
    const double phi_dot = (out.command.phi - s.phi) / 0.2;
    s = m->step(s, out.command.v, phi_dot, dt);
  }
  return dy;
}

TEST(Ttb, ClosedLoopForwardAndReverseConverge) {
  EXPECT_LT(std::fabs(ttbClosedLoop(0.5, 35.0)), 0.01);
  EXPECT_LT(std::fabs(ttbClosedLoop(-0.5, 35.0)), 0.01);
}

TEST(Ttb, SequentialFusionStopsAtCloseObstacle) {
  TrajectoryTrackingBehaviour ttb;
  const auto t = ttb.fromErrors({0.2, -0.1, 0.05}, 1.0, 0.05).command;
  BayesianAvoidance oa;
  std::array<double, 8> d{10, 10, 10, 10, 10, 10, 10, 10};
  auto r = oa.fuse(t.v, t.phi, d);
  EXPECT_NEAR(r.v, 1.087, 0.0125 + 1e-9);
  EXPECT_NEAR(r.phi, 0.050, 0.005 + 1e-9);
  for (double d5 : {1.2, 1.0, 0.6, 0.3}) {
    d[4] = d5;
    r = oa.fuse(t.v, t.phi, d);
    EXPECT_LT(r.v, 0.02) << "D5 = " << d5;
  }
  d[4] = 2.0;
  r = oa.fuse(t.v, t.phi, d);
  EXPECT_NEAR(r.v, 0.150, 0.0125 + 1e-9);
  EXPECT_NEAR(r.phi, -0.380, 0.005 + 1e-9);
}

TEST(Selector, StartsInFlatWhenInsideTheDomain) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::straight(1.0), 20.0, 0.05);
  ControlLawSelector sel;
  sel.start();
  const auto out = sel.update(*m, tr, test::stateAtFlat(*m, Vec2(0, 0.1), 0.0, 0.0, 0.0), 0.05);
  EXPECT_EQ(out.mode, ControlMode::kFlat);
  EXPECT_TRUE(out.reinit_flat);
  EXPECT_EQ(out.last_reason, SwitchReason::kStart);
  EXPECT_NEAR(out.tau, 0.05, 1e-12);
}

// The lateral error hovers around the 1 m boundary (+-5 cm, alternating every tick): exactly one switch
// to TTB and none back, because coming back needs < 0.5 m for 0.5 s.
TEST(Selector, NoChatteringAtTheDistanceBoundary) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::straight(0.0001), 100.0, 0.05);
  ControlLawSelector sel;
  sel.start();
  int switches = 0;
  for (int n = 0; n < 400; ++n) {
    const double off = 1.0 + ((n % 2) ? 0.05 : -0.05);
    const auto out = sel.update(*m, tr, test::stateAtFlat(*m, Vec2(0, off), 0.0, 0.0, 0.0), 0.05);
    if (n > 0 && out.switched) ++switches;
  }
  EXPECT_EQ(switches, 1);
  EXPECT_EQ(sel.mode(), ControlMode::kTtb);
  // Same at the heading boundary (15°).
  ControlLawSelector sel2;
  sel2.start();
  switches = 0;
  for (int n = 0; n < 400; ++n) {
    const double th = rad(15.0) + ((n % 2) ? 0.01 : -0.01);
    const auto out = sel2.update(*m, tr, test::stateAtFlat(*m, Vec2(0, 0), th, 0.0, 0.0), 0.05);
    if (n > 0 && out.switched) ++switches;
  }
  EXPECT_EQ(switches, 1);
  EXPECT_EQ(sel2.lastReason(), SwitchReason::kHeadingOut);
}

TEST(Selector, BackToFlatNeedsTheInnerBoundForTheDwellTime) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::straight(0.0001), 100.0, 0.05);
  ControlLawSelector sel;
  sel.start();
  sel.update(*m, tr, test::stateAtFlat(*m, Vec2(0, 1.2), 0.0, 0.0, 0.0), 0.05);
  ASSERT_EQ(sel.update(*m, tr, test::stateAtFlat(*m, Vec2(0, 1.2), 0.0, 0.0, 0.0), 0.05).mode, ControlMode::kTtb);
  // 0.7 m: between the bounds -> stays TTB.
  for (int n = 0; n < 40; ++n) EXPECT_EQ(sel.update(*m, tr, test::stateAtFlat(*m, Vec2(0, 0.7), 0, 0, 0), 0.05).mode, ControlMode::kTtb);
  // 0.3 m: flat after 0.5 s (10 ticks), and the flat law is re-initialised exactly once.
  int reinit = 0, n_flat = -1;
  for (int n = 0; n < 20; ++n) {
    const auto out = sel.update(*m, tr, test::stateAtFlat(*m, Vec2(0, 0.3), 0, 0, 0), 0.05);
    reinit += out.reinit_flat ? 1 : 0;
    if (out.mode == ControlMode::kFlat && n_flat < 0) n_flat = n;
  }
  EXPECT_EQ(reinit, 1);
  EXPECT_EQ(n_flat, 9);
  EXPECT_EQ(sel.lastReason(), SwitchReason::kBackInDomain);
}

// The car stands still while the reference runs away at 1 m/s: flat -> ttb (distance), time control
// slows tau, -> frozen (too far behind) with tau constant; the car then drives up to the frozen point
// and the nominal point is released (caught up).
TEST(Selector, TimeControlFreezesAndReleasesTheNominalPosition) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::straight(1.0), 60.0, 0.05);
  SelectorOptions o;
  o.flat_time_control_lag = 0.0;  // the ttb/frozen path (flat-mode time control: flat_tracking_lag_test)
  ControlLawSelector sel(o);
  sel.start();
  VehicleState still = test::stateAtFlat(*m, Vec2(0, 0), 0, 0, 0);
  SelectorOutput out;
  bool saw_ttb = false, slowed = false;
  for (int n = 0; n < 200; ++n) {
    out = sel.update(*m, tr, still, 0.05);
    saw_ttb |= out.mode == ControlMode::kTtb;
    slowed |= out.mode == ControlMode::kTtb && out.tau_rate < 0.9 && out.tau_rate > 0.0;
  }
  EXPECT_TRUE(saw_ttb);
  EXPECT_TRUE(slowed);
  EXPECT_EQ(out.mode, ControlMode::kFrozen);
  EXPECT_EQ(out.last_reason, SwitchReason::kTooFarBehind);
  const double tau_frozen = out.tau;
  EXPECT_GT(out.frozen_for_s, 1.0);
  for (int n = 0; n < 20; ++n) EXPECT_EQ(sel.update(*m, tr, still, 0.05).tau, tau_frozen);
  // Drive up: H at 0.3 m behind the frozen point -> released.
  const Vec2 frozen_point = sampleAt(tr, tau_frozen).y;
  out = sel.update(*m, tr, test::stateAtFlat(*m, frozen_point - Vec2(0.3, 0), 0, 0, 0), 0.05);
  EXPECT_EQ(out.mode, ControlMode::kTtb);
  EXPECT_EQ(out.last_reason, SwitchReason::kCaughtUp);
  EXPECT_GT(out.tau, tau_frozen);
  EXPECT_EQ(out.frozen_for_s, 0.0);
}

TEST(Selector, TauStopsAtTheEnd) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::straight(1.0), 2.0, 0.05);
  ControlLawSelector sel;
  sel.start();
  SelectorOutput out;
  for (int n = 0; n < 100; ++n) out = sel.update(*m, tr, test::stateAtFlat(*m, sampleAt(tr, n * 0.05).y, 0, 0, 1), 0.05);
  EXPECT_NEAR(out.tau, 2.0, 1e-9);
}

}  // namespace
}  // namespace bisnav
