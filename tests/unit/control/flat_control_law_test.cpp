// Tech-notes §2.6 worked example (verify/track_sym.py), closed-loop convergence (symmetric, linear
// coupling k = -0.5 as track_gen.py, reverse), cusp handling, re-initialisation.
#include "navigation/control/flat_control_law.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "navigation/control/trajectory_reference.hpp"
#include "tests/unit/control/control_test_util.hpp"

namespace bisnav {
namespace {

TEST(FlatControlLaw, GainsFromPoles) {
  const auto g = FlatLawGains::fromPoles(1, 1, 1);
  EXPECT_DOUBLE_EQ(g.k0, 1);
  EXPECT_DOUBLE_EQ(g.k1, 3);
  EXPECT_DOUBLE_EQ(g.k2, 3);
  const auto h = FlatLawGains::fromPoles(1, 2, 3);
  EXPECT_DOUBLE_EQ(h.k0, 6);
  EXPECT_DOUBLE_EQ(h.k1, 11);
  EXPECT_DOUBLE_EQ(h.k2, 6);
}

TEST(FlatControlLaw, WorkedExampleOfTechNotes26) {
  auto m = test::model();
  ASSERT_TRUE(m);
  FlatControlLaw law(m);
  // Measured F = (0.3, -0.4), theta = 0.05, phi = 0.10  ->  R = F - L u_theta.
  VehicleState s;
  s.theta = 0.05;
  s.phi = 0.10;
  s.x = 0.3 - 1.2 * std::cos(0.05);
  s.y = -0.4 - 1.2 * std::sin(0.05);
  law.reset(s, 0.9, 0.0);
  FlatReference ref{Vec2(0, 0), Vec2(1, 0), Vec2(0, 0.2), Vec2(-0.04, 0)};
  const auto out = law.update(s, ref, 0.01);
  EXPECT_NEAR(out.h.x(), -0.29925015623698, 1e-10);
  EXPECT_NEAR(out.h.y(), -0.42998750156241, 1e-10);
  EXPECT_NEAR(out.kappa, 0.16722445347575, 1e-9);
  EXPECT_NEAR(out.w.x(), 0.58293375958807, 1e-9);
  EXPECT_NEAR(out.w.y(), 0.48919616105003, 1e-9);
  EXPECT_NEAR(out.j, 0.62704063092684, 1e-8);
  EXPECT_NEAR(out.sigma, 0.56722252862826, 1e-8);
  EXPECT_NEAR(out.phi_dot, 0.33694151134062, 1e-8);
  EXPECT_NEAR(out.command.v, 0.90451882656041, 1e-9);
  EXPECT_FALSE(out.cusp);
  EXPECT_NEAR(law.compensatorSpeed(), 0.9, 1e-12);            // v += a dt with a = 0
  EXPECT_NEAR(law.compensatorAccel(), 0.62704063092684 * 0.01, 1e-9);
}

// Closed loop as track_sym.py / track_gen.py: H starts 0.3 m behind and 0.5 m right of the reference,
// heading error 0.1 rad, phi = 0, compensator v = 0.8 (sign of the motion).
double closedLoopError(double k, double v0, double t_end, double* phi_end = nullptr) {
  auto m = test::model(k);
  if (!m) return 1e9;
  const auto law_ref = test::circle(5.0, v0);
  FlatControlLaw law(m);
  const double dt = 0.01;
  VehicleState s = test::stateAtFlat(*m, law_ref.y(0) - Vec2(0.3, 0.5), 0.1, 0.0, 0.0);
  law.reset(s, std::copysign(0.8, v0), 0.0);
  double e = 0.0;
  for (int n = 0; n * dt < t_end - 1e-9; ++n) {
    const double t = n * dt;
    FlatReference ref{law_ref.y(t), law_ref.dy(t), law_ref.ddy(t), law_ref.dddy(t)};
    const auto out = law.update(s, ref, dt);
    s = m->step(s, out.command.v, out.phi_dot, dt);
  }
  const double t = t_end;
  e = (m->flatPoint(s) - law_ref.y(t)).norm();
  if (phi_end) *phi_end = s.phi;
  return e;
}

TEST(FlatControlLaw, ClosedLoopSymmetricConverges) {
  double phi = 0.0;
  EXPECT_LT(closedLoopError(-1.0, 1.0, 15.0), 1e-4);
  EXPECT_LT(closedLoopError(-1.0, 1.0, 30.0, &phi), 1e-6);
  EXPECT_NEAR(phi, std::atan(1.2 / 10.0), 1e-5);  // atan(L / (2 R)) = 0.1194289
}

TEST(FlatControlLaw, ClosedLoopLinearCouplingConverges) {
  double phi = 0.0;
  EXPECT_LT(closedLoopError(-0.5, 1.0, 15.0), 1e-4);
  EXPECT_LT(closedLoopError(-0.5, 1.0, 30.0, &phi), 1e-5);
  EXPECT_NEAR(phi, 0.158986, 1e-4);  // kappa^-1(0.2), tech-notes §2.6
}

TEST(FlatControlLaw, ReverseTrackingConverges) {
  EXPECT_LT(closedLoopError(-1.0, -1.0, 15.0), 1e-4);
  EXPECT_LT(closedLoopError(-0.5, -1.0, 15.0), 1e-4);
}

// Forward 0 -> 3 m, stop, reverse back: x*(t) = 1.5 (1 - cos(pi t / 6)) for t in [0, 12] (cusp at t = 6).
TEST(FlatControlLaw, CuspStopsAndChangesDirection) {
  auto m = test::model();
  ASSERT_TRUE(m);
  const double w = std::acos(-1.0) / 6.0;
  test::FlatLaw cusp{[=](double t) { return Vec2(1.5 * (1 - std::cos(w * t)), 0.0); },
                     [=](double t) { return Vec2(1.5 * w * std::sin(w * t), 0.0); },
                     [=](double t) { return Vec2(1.5 * w * w * std::cos(w * t), 0.0); },
                     [=](double t) { return Vec2(-1.5 * w * w * w * std::sin(w * t), 0.0); }, 1};
  FlatControlLaw law(m);
  VehicleState s = test::stateAtFlat(*m, Vec2(0.0, 0.05), 0.0, 0.0, 0.0);
  law.reset(s);
  const double dt = 0.01;
  bool saw_forward = false, saw_reverse = false, saw_cusp = false;
  double max_err_late = 0.0;
  for (int n = 0; n * dt < 12.0; ++n) {
    const double t = n * dt;
    const auto out = law.update(s, {cusp.y(t), cusp.dy(t), cusp.ddy(t), cusp.dddy(t)}, dt);
    ASSERT_TRUE(std::isfinite(out.command.v) && std::isfinite(out.phi_dot)) << "t=" << t;
    saw_forward |= out.command.v > 0.3;
    saw_reverse |= out.command.v < -0.3;
    saw_cusp |= out.cusp;
    s = m->step(s, out.command.v, out.phi_dot, dt);
    if (t > 8.0) max_err_late = std::max(max_err_late, (m->flatPoint(s) - cusp.y(t + dt)).norm());
  }
  EXPECT_TRUE(saw_forward);
  EXPECT_TRUE(saw_reverse);
  EXPECT_TRUE(saw_cusp);
  EXPECT_LT(max_err_late, 0.05);
  EXPECT_LT(std::fabs(s.phi), 0.05);
}

TEST(FlatControlLaw, ResetTakesTheMeasuredSpeed) {
  auto m = test::model();
  FlatControlLaw law(m);
  VehicleState s;
  s.phi = 0.2;
  s.v = 1.0;
  law.reset(s);
  EXPECT_NEAR(law.compensatorSpeed(), std::cos(0.2), 1e-12);  // v_H = v_F cos(phi), symmetric
  EXPECT_EQ(law.compensatorAccel(), 0.0);
}

TEST(FlatControlLaw, NotifyAppliedKeepsTheAppliedAcceleration) {
  auto m = test::model();
  FlatControlLaw law(m);
  VehicleState s;
  s.v = 0.5;
  law.reset(s, 0.5, 0.4);
  law.notifyApplied({0.55, 0.0}, {0.50, 0.0}, 0.3);  // shaped: resync to the applied speed AND accel
  EXPECT_NEAR(law.compensatorSpeed(), 0.55, 1e-12);
  EXPECT_NEAR(law.compensatorAccel(), 0.3, 1e-12);
  law.notifyApplied({0.555, 0.0}, {0.55, 0.0}, 0.0);  // within 2 cm/s: the compensator is kept
  EXPECT_NEAR(law.compensatorSpeed(), 0.55, 1e-12);
  EXPECT_NEAR(law.compensatorAccel(), 0.3, 1e-12);
}

TEST(FlatControlLaw, SteeringLeadAddsTauTimesRate) {
  auto m = test::model();
  FlatLawOptions with;
  with.steer_lead_s = 0.1;
  FlatControlLaw plain(m), lead(m, with);
  VehicleState s;
  s.v = 1.0;
  plain.reset(s, 1.0, 0.0);
  lead.reset(s, 1.0, 0.0);
  FlatReference ref;
  ref.y = Vec2(0.0, 0.2);  // 0.2 m to the left: the law steers left
  ref.dy = Vec2(1.0, 0.0);
  const auto a = plain.update(s, ref, 0.05), b = lead.update(s, ref, 0.05);
  ASSERT_GT(std::fabs(a.phi_dot), 1e-3);
  EXPECT_NEAR(b.command.phi, a.command.phi + 0.1 * a.phi_dot, 1e-12);
  EXPECT_NEAR(b.command.v, a.command.v, 1e-12);
}

TEST(TrajectoryReference, InterpolatesAndClamps) {
  auto m = test::model();
  const auto tr = test::sampleTrajectory(*m, test::straight(1.0), 5.0, 0.05);
  EXPECT_NEAR(sampleAt(tr, 1.025).y.x(), 1.025, 1e-12);
  EXPECT_NEAR(sampleAt(tr, -1.0).y.x(), 0.0, 1e-12);
  EXPECT_NEAR(sampleAt(tr, 99.0).y.x(), 5.0, 1e-9);
  EXPECT_NEAR(sampleAt(tr, 2.0).state.v, 1.0, 1e-12);
  EXPECT_EQ(nearestSample(tr, Vec2(2.51, 0.3), 0.0, 10.0), 50);
}

}  // namespace
}  // namespace bisnav
