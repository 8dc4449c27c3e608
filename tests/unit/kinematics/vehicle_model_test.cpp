// Tests of the bi-steerable car model against tech-notes §2 / §7 items 1-3 (values computed there
// by quadrature at 25-30 digits, scripts in shared/design/verify) and its defining properties.
#include "navigation/kinematics/vehicle_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace bisnav {
namespace {

std::shared_ptr<const VehicleModel> linearModel(double L, double k, double phi_max = 0.6) {
  VehicleParams p = cycabDefaults();
  p.wheelbase = L;
  p.coupling.k = k;
  p.limits.phi_max = phi_max;
  auto m = VehicleModel::create(p);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().toString());
  return *m;
}

TEST(VehicleModel, IcrTestVector) {  // §7 item 1
  auto m = linearModel(1.2, -0.5);
  const Vec2 c = m->icr(0.3);
  EXPECT_NEAR(c.x(), 0.393862105265, 1e-8);
  EXPECT_NEAR(c.y(), 2.60602466007, 1e-8);
  EXPECT_NEAR(m->icrAsymptoteX(), 0.4, 1e-12);
}

struct Row {
  double phi, P, Q, gamma, kappa;
};

TEST(VehicleModel, FlatGeometryTable) {  // §2.4 table, §7 item 2
  auto m = linearModel(1.2, -0.5);
  const Row rows[] = {
      {0.00, -0.800000000, 0.0, 0.0, 0.0},
      {0.05, -0.800500104, 4e-9, -2.084636e-5, 0.062539098},
      {0.10, -0.802001662, 1.34e-7, -1.670837e-4, 0.125313651},
      {0.20, -0.808026335, 4.317e-6, -1.346719e-3, 0.252537303},
      {0.30, -0.818131043, 3.3265e-5, -4.602112e-3, 0.383727058},
      {0.40, -0.832402995, 1.42988e-4, -1.109947e-2, 0.521259454},
  };
  for (const auto& r : rows) {
    for (double sgn : {1.0, -1.0}) {
      const FlatGeometry g = m->flat(sgn * r.phi);
      SCOPED_TRACE(sgn * r.phi);
      EXPECT_NEAR(g.P, r.P, 1e-8);                // P even
      EXPECT_NEAR(g.Q, sgn * r.Q, 1e-8);          // Q, gamma, kappa odd
      EXPECT_NEAR(g.gamma, sgn * r.gamma, 1e-8);
      EXPECT_NEAR(g.kappa, sgn * r.kappa, 1e-8);
    }
  }
  // Extra digits given at phi = 0.3 (§2.4).
  const FlatGeometry g = m->flatExact(0.3);
  EXPECT_NEAR(m->wheelbase() + g.P, 0.381868956515, 1e-10);
  EXPECT_NEAR(g.Q, 3.32653876602e-5, 1e-12);
  EXPECT_NEAR(1.0 / g.kappa, 2.60601899163, 1e-9);
  EXPECT_NEAR(g.dkappa, 1.33927821068, 1e-9);
  EXPECT_NEAR(g.dgamma, -0.0467072626378, 1e-8);
  EXPECT_NEAR(m->frontSpeedFromFlat(1.0, 0.3, 0.0), 1.04675387836, 1e-9);
  // Limits at phi = 0: P(0) = -L/(1-k), kappa'(0) = (1-k)/L.
  EXPECT_NEAR(m->flat(0.0).P, -1.2 / 1.5, 1e-12);
  EXPECT_NEAR(m->flat(0.0).dkappa, 1.5 / 1.2, 1e-12);
}

TEST(VehicleModel, ClosedFormsSymmetricAndStandard) {
  auto sym = linearModel(1.2, -1.0);
  auto std_car = linearModel(1.2, 0.0);
  for (double phi : {0.0, 0.1, 0.3, -0.3}) {
    EXPECT_DOUBLE_EQ(sym->flat(phi).P, -0.6);
    EXPECT_DOUBLE_EQ(std_car->flat(phi).P, -1.2);
    EXPECT_DOUBLE_EQ(sym->flat(phi).gamma, 0.0);
  }
  EXPECT_NEAR(sym->flat(0.3).kappa, 0.515560416, 1e-9);
  EXPECT_NEAR(std_car->flat(0.3).kappa, 0.257780208, 1e-9);
  // The closed form is the k -> -1 limit of the general construction.
  auto near_sym = linearModel(1.2, -0.999999);
  EXPECT_NEAR(near_sym->flat(0.3).kappa, 0.515560416, 1e-6);
  EXPECT_NEAR(near_sym->flat(0.3).P, -0.6, 1e-6);
}

TEST(VehicleModel, KappaDerivativeIsCPrimeTimesKappaSquared) {
  auto m = linearModel(1.2, -0.3);
  for (double phi : {0.05, 0.2, 0.45}) {
    const double h = 1e-6;
    const double numeric = (m->flatExact(phi + h).kappa - m->flatExact(phi - h).kappa) / (2 * h);
    EXPECT_NEAR(m->flatExact(phi).dkappa, numeric, 1e-7);
    const double ng = (m->flatExact(phi + h).gamma - m->flatExact(phi - h).gamma) / (2 * h);
    EXPECT_NEAR(m->flatExact(phi).dgamma, ng, 1e-7);
  }
}

TEST(VehicleModel, TableMatchesAdaptiveQuadrature) {
  std::mt19937_64 rng(7);
  for (double k : {-0.9, -0.5, -0.2, 0.3, 0.7}) {
    auto m = linearModel(1.4, k, 0.6);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    for (int i = 0; i < 40; ++i) {
      const double phi = u(rng);
      const FlatGeometry t = m->flat(phi), e = m->flatExact(phi);
      SCOPED_TRACE(testing::Message() << "k=" << k << " phi=" << phi);
      EXPECT_LE(std::fabs(t.P - e.P), 1e-9 * std::fabs(e.P));
      EXPECT_LE(std::fabs(t.kappa - e.kappa), 1e-9 * std::fabs(e.kappa));
      EXPECT_LE(std::fabs(t.dkappa - e.dkappa), 1e-9 * std::fabs(e.dkappa));
      // gamma and Q vanish like phi^3 and phi^5: relative error with an absolute floor of 1e-12.
      EXPECT_LE(std::fabs(t.gamma - e.gamma), 1e-9 * std::fabs(e.gamma) + 1e-12);
      EXPECT_LE(std::fabs(t.Q - e.Q), 1e-9 * std::fabs(e.Q) + 1e-12);
    }
  }
}

TEST(VehicleModel, PhiFromKappaInvertsKappa) {
  for (double k : {-1.0, -0.5, 0.0, 0.5}) {
    auto m = linearModel(1.2, k, 0.5);
    for (double phi = -0.5; phi <= 0.5; phi += 0.0137) {
      EXPECT_NEAR(m->phiFromKappa(m->flat(phi).kappa), phi, 1e-12) << "k=" << k;
    }
    EXPECT_DOUBLE_EQ(m->phiFromKappa(10.0), 0.5);
    EXPECT_DOUBLE_EQ(m->phiFromKappa(-10.0), -0.5);
  }
}

TEST(VehicleModel, RecoveryFromFlatOutputWorkedExample) {  // §2.5, §7 item 3
  auto m = linearModel(1.2, -1.0);
  const FlatRecovery r = m->fromFlatDerivatives({1, 0.1}, {1, 0.2}, {0, 0.2}, {0, 0}, +1);
  EXPECT_NEAR(r.state.theta, 0.19739555984988, 1e-10);
  EXPECT_NEAR(r.kappa, 0.18857320686364, 1e-10);
  EXPECT_NEAR(r.state.phi, 0.11266479316411, 1e-10);
  const Vec2 F = r.state.pose() * Vec2(1.2, 0.0);
  EXPECT_NEAR(F.x(), 1.58834840541455, 1e-10);
  EXPECT_NEAR(F.y(), 0.21766968108291, 1e-10);
  EXPECT_NEAR(r.state.x, 0.41165159458545, 1e-10);
  EXPECT_NEAR(r.state.y, -0.01766968108291, 1e-10);
  EXPECT_NEAR(r.v_flat, 1.01980390271856, 1e-10);
  EXPECT_NEAR(r.state.v, 1.02631067882365, 1e-10);
  EXPECT_NEAR(r.accel, 0.03922322702764, 1e-10);
  EXPECT_NEAR(r.dkappa_dt, -0.02175844694580, 1e-10);
  EXPECT_NEAR(r.phi_dot, -0.01289005550877, 1e-10);

  const FlatRecovery rev = m->fromFlatDerivatives({0, 0}, {-0.5, 0}, {0, 0.05}, {0, 0}, -1);
  EXPECT_NEAR(wrapAngle(rev.state.theta), 0.0, 1e-12);
  EXPECT_NEAR(rev.kappa, 0.2, 1e-12);
  EXPECT_NEAR(rev.state.phi, 0.119429, 1e-6);
  EXPECT_NEAR(rev.state.v, -0.503587, 1e-6);
}

// The defining property of the flat output (§2.3): for any inputs, H's velocity heading equals
// theta + gamma(phi) (+pi in reverse) and its path curvature equals kappa(phi). Checked by finite
// differences on trajectories integrated with step().
TEST(VehicleModel, FlatOutputPropertyRandomised) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> uk(-1.0, 0.8), ua(-1.0, 1.0), uw(0.8, 2.0);
  for (int trial = 0; trial < 12; ++trial) {
    const double k = uk(rng);
    auto m = linearModel(1.0 + 0.5 * (ua(rng) + 1.0), k, 1.0);
    const double sign = trial % 3 == 2 ? -1.0 : 1.0;  // some runs in reverse
    const double a1 = ua(rng), a2 = ua(rng), w1 = uw(rng), w2 = uw(rng), p1 = 0.3 * ua(rng);
    auto v_of = [&](double t) { return sign * (1.0 + 0.4 * std::sin(w1 * t + a1)); };
    // |phi - p1| <= 0.25 / 0.8 * 2, so phi stays inside the 1.0 rad limit (no saturation).
    auto phidot_of = [&](double t) { return 0.25 * std::cos(w2 * t + a2); };
    const double dt = 5e-4;
    VehicleState s;
    s.phi = p1;
    std::vector<VehicleState> states;
    std::vector<Vec2> hs;
    for (int i = 0; i < 12000; ++i) {
      states.push_back(s);
      hs.push_back(m->flatPoint(s));
      const double t = i * dt + 0.5 * dt;
      s = m->step(s, v_of(t), phidot_of(t), dt);
    }
    for (int i = 100; i < 11900; i += 500) {
      ASSERT_LT(std::fabs(states[i].phi), 0.99);
      const Vec2 d1 = (hs[i + 1] - hs[i - 1]) / (2 * dt);
      const Vec2 d2 = (hs[i + 1] - 2.0 * hs[i] + hs[i - 1]) / (dt * dt);
      const FlatGeometry g = m->flat(states[i].phi);
      // H moves along +-(theta + gamma): the sign is that of the flat speed v_H, which can differ from
      // the sign of v_F when the steering moves fast (the gamma' phi' term, §2.3).
      const double t = i * dt;
      const double v_h = m->flatSpeedFromFront(v_of(t), states[i].phi, phidot_of(t));
      if (std::fabs(v_h) < 0.2) continue;  // finite differences of the curvature are ill-conditioned near a stop
      const double hs = v_h < 0 ? -1.0 : 1.0;
      SCOPED_TRACE(testing::Message() << "k=" << k << " i=" << i << " phi=" << states[i].phi << " vh=" << v_h);
      EXPECT_NEAR(d1.norm(), std::fabs(v_h), 1e-5);
      const double heading = std::atan2(d1.y(), d1.x()) + (hs < 0 ? kPi : 0.0);
      const double curvature = hs * (d1.x() * d2.y() - d1.y() * d2.x()) / std::pow(d1.norm(), 3);
      SCOPED_TRACE(testing::Message() << "k=" << k << " i=" << i);
      EXPECT_NEAR(angleDiff(heading, states[i].theta + g.gamma), 0.0, 1e-6);
      EXPECT_NEAR(curvature, g.kappa, 1e-6);
    }
  }
}

TEST(VehicleModel, StateFlatRoundTrip) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double k : {-1.0, -0.6, 0.0, 0.4}) {
    auto m = linearModel(1.2, k, 0.5);
    for (int i = 0; i < 100; ++i) {
      VehicleState s{10 * u(rng), 10 * u(rng), 3.0 * u(rng), 0.5 * u(rng), 0.0};
      const VehicleState r = m->fromFlat(m->toFlat(s));
      EXPECT_NEAR(r.x, s.x, 1e-9);
      EXPECT_NEAR(r.y, s.y, 1e-9);
      EXPECT_NEAR(angleDiff(r.theta, s.theta), 0.0, 1e-9);
      EXPECT_NEAR(r.phi, s.phi, 1e-9);
    }
  }
}

// state + controls -> flat derivatives -> state + controls, forward and reverse.
TEST(VehicleModel, ControlsRoundTripForwardAndReverse) {
  for (double k : {-1.0, -0.5, 0.0}) {
    auto m = linearModel(1.2, k, 0.5);
    for (double v_front : {1.3, -0.7}) {
      VehicleState s{2.0, -1.0, 0.7, 0.21, v_front};
      const double phi_dot = 0.15, accel = 0.2, jerk = 0.0;
      const FlatGeometry g = m->flat(s.phi);
      const double v_h = m->flatSpeedFromFront(v_front, s.phi, phi_dot);
      const double tau = s.theta + g.gamma, kappa = g.kappa, dkappa = g.dkappa * phi_dot;
      const Vec2 T(std::cos(tau), std::sin(tau)), N(-std::sin(tau), std::cos(tau));
      // §2.6: y' = v T, y'' = a T + v^2 kappa N, y''' = (j - v^3 kappa^2) T + v (3 a kappa + v kappa') N.
      const Vec2 dy = v_h * T;
      const Vec2 ddy = accel * T + v_h * v_h * kappa * N;
      const Vec2 dddy = (jerk - v_h * v_h * v_h * kappa * kappa) * T + v_h * (3 * accel * kappa + v_h * dkappa) * N;
      const Vec2 y = m->flatPoint(s);
      const FlatRecovery r = m->fromFlatDerivatives(y, dy, ddy, dddy, v_front > 0 ? 1 : -1);
      SCOPED_TRACE(testing::Message() << "k=" << k << " v=" << v_front);
      EXPECT_NEAR(r.state.x, s.x, 1e-9);
      EXPECT_NEAR(r.state.y, s.y, 1e-9);
      EXPECT_NEAR(angleDiff(r.state.theta, s.theta), 0.0, 1e-9);
      EXPECT_NEAR(r.state.phi, s.phi, 1e-9);
      EXPECT_NEAR(r.state.v, v_front, 1e-9);
      EXPECT_NEAR(r.phi_dot, phi_dot, 1e-9);
      EXPECT_NEAR(r.accel, accel, 1e-9);
    }
  }
}

TEST(VehicleModel, StepConstantSteeringIsExactCircle) {
  auto m = linearModel(1.2, -0.5, 0.5);
  VehicleState s{1.0, 2.0, 0.3, 0.25, 0.0};
  const FlatGeometry g = m->flat(s.phi);
  const double omega = 1.0 * std::sin(0.25 - m->rearSteer(0.25)) / (1.2 * std::cos(m->rearSteer(0.25)));
  const double period = 2 * kPi / omega;
  VehicleState e = m->step(s, 1.0, 0.0, period);
  EXPECT_NEAR(e.x, s.x, 1e-9);
  EXPECT_NEAR(e.y, s.y, 1e-9);
  EXPECT_NEAR(angleDiff(e.theta, s.theta), 0.0, 1e-9);
  (void)g;
  // One big step equals many small ones (steering sweep), and phi stops at its limit.
  VehicleState a = s, b = s;
  a = m->step(a, 1.2, 0.4, 2.0);
  for (int i = 0; i < 2000; ++i) b = m->step(b, 1.2, 0.4, 1e-3);
  EXPECT_NEAR(a.x, b.x, 1e-8);
  EXPECT_NEAR(a.y, b.y, 1e-8);
  EXPECT_NEAR(a.phi, 0.5, 1e-15);
  EXPECT_NEAR(b.phi, 0.5, 1e-15);
}

TEST(VehicleModel, TableCouplingSmoothAndAccurate) {
  VehicleParams p = cycabDefaults();
  p.coupling.kind = SteeringCoupling::Kind::kTable;
  // A calibrated, slightly non-linear rear/front curve (about -0.6 phi, saturating).
  for (int i = 0; i <= 10; ++i) {
    const double phi = 0.05 * i;
    p.coupling.table_phi.push_back(phi);
    p.coupling.table_phi_rear.push_back(-0.6 * phi + 0.3 * phi * phi * phi);
  }
  p.limits.phi_max = 0.45;
  auto r = VehicleModel::create(p);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  auto m = *r;
  EXPECT_NEAR(m->rearSteer(0.2), -0.6 * 0.2 + 0.3 * 0.008, 1e-4);
  EXPECT_NEAR(m->rearSteer(-0.2), -m->rearSteer(0.2), 1e-15);
  for (double phi = 0.01; phi < 0.45; phi += 0.037) {
    const FlatGeometry t = m->flat(phi), e = m->flatExact(phi);
    EXPECT_LE(std::fabs(t.kappa - e.kappa), 1e-9 * std::fabs(e.kappa));
    EXPECT_LE(std::fabs(t.P - e.P), 1e-9 * std::fabs(e.P));
    EXPECT_GT(e.dkappa, 0.0);
  }
}

TEST(VehicleModel, RejectsInvalidParameters) {
  VehicleParams p = cycabDefaults();
  p.coupling.k = 1.0;
  auto r = VehicleModel::create(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("coupling.k"), std::string::npos);
  EXPECT_NE(r.error().message.find("[-1, 1)"), std::string::npos);
  p = cycabDefaults();
  p.limits.phi_max = 0.0;
  r = VehicleModel::create(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("phi_max"), std::string::npos);
  p = cycabDefaults();
  p.footprint.clear();
  EXPECT_FALSE(VehicleModel::create(p).ok());
}

}  // namespace
}  // namespace bisnav
