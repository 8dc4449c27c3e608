#include "navigation/control/trajectory_tracking_behaviour.hpp"

#include <algorithm>
#include <cmath>

#include "navigation/core/angle.hpp"

namespace bisnav {
namespace {

double dist(double x, double y, double s) {
  const double z = (x - y) / s;
  return std::exp(-0.5 * z * z);
}

}  // namespace

TtbOutput TrajectoryTrackingBehaviour::fromErrors(const TtbErrors& e, double vr, double pr) const {
  const double pm = opt_.phi_max;
  auto clip = [pm](double x) { return std::clamp(x, -pm, pm); };
  TtbOutput out;
  auto& d = out.diagnosis;
  d.errors = e;
  d.speed = {vr + opt_.k_x * e.dx, opt_.s_x0 * (1.0 + std::fabs(e.dx) / 0.5), 0.0};
  d.lateral = {clip(pr + opt_.k_y * e.dy), opt_.s_y0 * (1.0 + std::fabs(e.dy) / 0.5), 0.0};
  const double sgn = std::copysign(1.0, vr);
  d.orientation = {clip(pr + sgn * opt_.k_theta * e.dtheta), opt_.s_th0 * (1.0 + std::fabs(e.dtheta) / 0.3), 0.0};
  d.ref_speed = {vr, opt_.s_vr, 0.0};
  d.ref_steer = {pr, opt_.s_phir, 0.0};
  auto w = [](const TtbTerm& t) { return 1.0 / (t.tolerance * t.tolerance); };
  const double v = (d.speed.target * w(d.speed) + d.ref_speed.target * w(d.ref_speed)) / (w(d.speed) + w(d.ref_speed));
  const double p = clip((d.lateral.target * w(d.lateral) + d.orientation.target * w(d.orientation) +
                         d.ref_steer.target * w(d.ref_steer)) /
                        (w(d.lateral) + w(d.orientation) + w(d.ref_steer)));
  out.command = {v, p};
  for (TtbTerm* t : {&d.speed, &d.ref_speed}) t->consistency = dist(v, t->target, t->tolerance);
  for (TtbTerm* t : {&d.lateral, &d.orientation, &d.ref_steer}) t->consistency = dist(p, t->target, t->tolerance);
  d.consistency = d.speed.consistency * d.lateral.consistency * d.orientation.consistency * d.ref_speed.consistency *
                  d.ref_steer.consistency;
  return out;
}

TtbErrors TrajectoryTrackingBehaviour::errors(const VehicleModel& model, const VehicleState& m, const TrajectorySample& r) {
  const FlatGeometry g = model.flat(m.phi);
  const double psi = m.theta + g.gamma;
  const Vec2 u(std::cos(psi), std::sin(psi));
  const Vec2 n(-u.y(), u.x());
  const Vec2 d = r.y - model.flatPoint(m);
  return {d.dot(u), d.dot(n), angleDiff(r.state.theta, m.theta)};
}

TtbOutput TrajectoryTrackingBehaviour::compute(const VehicleModel& model, const VehicleState& m,
                                               const TrajectorySample& r) const {
  return fromErrors(errors(model, m, r), r.state.v, r.state.phi);
}

}  // namespace bisnav
