#pragma once
// Helpers for the control tests: a symmetric CyCab model and simple analytic trajectories.
#include <cmath>
#include <functional>
#include <memory>

#include "navigation/core/trajectory.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav::test {

inline std::shared_ptr<const VehicleModel> model(double k = -1.0, double phi_max = 0.40) {
  VehicleParams p = cycabDefaults();
  p.coupling.kind = SteeringCoupling::Kind::kLinear;
  p.coupling.k = k;
  p.limits.phi_max = phi_max;
  auto m = VehicleModel::create(p);
  if (!m.ok()) return nullptr;
  return m.value();
}

// A trajectory from a flat-output law y(t) with derivatives (analytic), sampled at dt.
struct FlatLaw {
  std::function<Vec2(double)> y, dy, ddy, dddy;
  int direction = 1;
};

inline Trajectory sampleTrajectory(const VehicleModel& m, const FlatLaw& law, double duration, double dt,
                                   std::function<int(double)> direction = {}) {
  Trajectory tr;
  tr.dt = dt;
  double s = 0.0;
  Vec2 prev = law.y(0.0);
  for (int i = 0; i * dt <= duration + 1e-9; ++i) {
    const double t = i * dt;
    TrajectorySample smp;
    smp.t = t;
    smp.y = law.y(t);
    smp.dy = law.dy(t);
    smp.ddy = law.ddy(t);
    smp.dddy = law.dddy(t);
    smp.direction = direction ? direction(t) : law.direction;
    s += (smp.y - prev).norm();
    prev = smp.y;
    smp.s = s;
    if (smp.dy.norm() > 1e-6) {
      const FlatRecovery r = m.fromFlatDerivatives(smp.y, smp.dy, smp.ddy, smp.dddy, smp.direction);
      smp.state = r.state;
      smp.kappa = r.kappa;
      smp.phi_dot = r.phi_dot;
      smp.tau = r.state.theta;
    } else if (!tr.samples.empty()) {
      smp.state = tr.samples.back().state;
      smp.state.v = 0.0;
      smp.kappa = tr.samples.back().kappa;
      smp.tau = tr.samples.back().tau;
    }
    tr.samples.push_back(smp);
  }
  tr.length = s;
  return tr;
}

// Straight line along +x at speed v (v < 0: reverse, body facing +x), starting at x0.
inline FlatLaw straight(double v, double x0 = 0.0) {
  return {[=](double t) { return Vec2(x0 + v * t, 0.0); }, [=](double) { return Vec2(v, 0.0); },
          [](double) { return Vec2(0.0, 0.0); }, [](double) { return Vec2(0.0, 0.0); }, v < 0 ? -1 : 1};
}

// Circle of radius r about (0, r) at signed speed v (counter-clockwise for v > 0), as in track_sym.py.
inline FlatLaw circle(double r, double v) {
  const double w = v / r;
  return {[=](double t) { return Vec2(r * std::sin(w * t), r * (1 - std::cos(w * t))); },
          [=](double t) { return Vec2(v * std::cos(w * t), v * std::sin(w * t)); },
          [=](double t) { return Vec2(-v * w * std::sin(w * t), v * w * std::cos(w * t)); },
          [=](double t) { return Vec2(-v * w * w * std::cos(w * t), -v * w * w * std::sin(w * t)); },
          v < 0 ? -1 : 1};
}

// State with flat output at h, heading theta, steering phi, front speed v.
inline VehicleState stateAtFlat(const VehicleModel& m, const Vec2& h, double theta, double phi, double v) {
  VehicleState s;
  s.theta = theta;
  s.phi = phi;
  s.v = v;
  const Vec2 hb = m.flatPointBody(phi);  // H in the body frame (R at origin)
  const Vec2 u(std::cos(theta), std::sin(theta)), n(-u.y(), u.x());
  const Vec2 r = h - hb.x() * u - hb.y() * n;
  s.x = r.x();
  s.y = r.y();
  return s;
}

}  // namespace bisnav::test
