#include "navigation/control/flat_control_law.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace bisnav {

FlatLawGains FlatLawGains::fromPoles(double p1, double p2, double p3) {
  return {p1 * p2 * p3, p1 * p2 + p1 * p3 + p2 * p3, p1 + p2 + p3};
}

FlatControlLaw::FlatControlLaw(std::shared_ptr<const VehicleModel> model, const FlatLawOptions& options)
    : model_(std::move(model)), opt_(options) {}

void FlatControlLaw::reset(const VehicleState& m) {
  reset(m, model_->flatSpeedFromFront(m.v, m.phi, 0.0), 0.0);
}

void FlatControlLaw::reset(const VehicleState& m, double v_flat, double accel) {
  v_ = v_flat;
  a_ = accel;
  phi_cmd_ = m.phi;
}

FlatLawOutput FlatControlLaw::update(const VehicleState& m, const FlatReference& ref, double dt) {
  FlatLawOutput out;
  const FlatGeometry g = model_->flat(m.phi);
  const double psi = m.theta + g.gamma;
  const Vec2 T(std::cos(psi), std::sin(psi));
  const Vec2 N(-T.y(), T.x());
  out.h = model_->flatPoint(m);
  out.kappa = g.kappa;
  const double v = v_, a = a_, k = g.kappa;
  const Vec2 dy = v * T;
  const Vec2 ddy = a * T + v * v * k * N;
  const auto& kk = opt_.gains;
  out.error = out.h - ref.y;
  out.w = ref.dddy - kk.k2 * (ddy - ref.ddy) - kk.k1 * (dy - ref.dy) - kk.k0 * out.error;
  if (std::fabs(v) < opt_.v_min) {
    out.cusp = true;
    out.j = out.w.dot(T);
    out.sigma = 0.0;
  } else {
    out.j = out.w.dot(T) + v * v * v * k * k;
    const double num = out.w.dot(N) - 3.0 * a * v * k;
    const double vr = opt_.v_regular;
    // Exact inverse above v_regular; below it sigma fades as v^2 (continuous at v_regular), so the
    // steering does not slam to its stop when the speed passes through zero at a cusp.
    out.sigma = std::fabs(v) >= vr ? num / (v * v) : num * v * v / (vr * vr * vr * vr);
  }
  out.phi_dot = out.sigma / g.dkappa;
  if (ref.has_steering && opt_.steer_follow_gain > 0.0 && std::fabs(v) < opt_.v_regular) {
    // Low speed: blend from the (faded) law to following the plan's steering. out.sigma already holds
    // f x (the exact sigma), so f phi'_law = out.phi_dot.
    const double r = std::fabs(v) < opt_.v_min ? 0.0 : std::fabs(v) / opt_.v_regular;
    const double f = r * r * r * r;
    out.phi_dot += (1.0 - f) * (ref.phi_dot + opt_.steer_follow_gain * (ref.phi - phi_cmd_));
  }
  out.command.v = model_->frontSpeedFromFlat(v + opt_.speed_lead_s * a, m.phi, out.phi_dot);
  // Advance the compensator and the steering target.
  const double phi_max = model_->params().limits.phi_max;
  phi_cmd_ = std::clamp(phi_cmd_ + out.phi_dot * dt, m.phi - opt_.max_phi_lead, m.phi + opt_.max_phi_lead);
  phi_cmd_ = std::clamp(phi_cmd_, -phi_max, phi_max);
  out.command.phi = std::clamp(phi_cmd_ + opt_.steer_lead_s * out.phi_dot, -phi_max, phi_max);
  v_ += a * dt;
  a_ += out.j * dt;
  // Anti-windup on the measured speed (the longitudinal twin of max_phi_lead): when the car is held back
  // (avoidance, limiter, actuator lag) the compensator may lead the measured v_H by at most max_v_lead,
  // and its acceleration does not push further out.
  const double vm = model_->flatSpeedFromFront(m.v, m.phi, 0.0);
  if (!(opt_.max_v_lead > 0.0)) return out;
  if (v_ > vm + opt_.max_v_lead) {
    v_ = vm + opt_.max_v_lead;
    a_ = std::min(a_, 0.0);
  } else if (v_ < vm - opt_.max_v_lead) {
    v_ = vm - opt_.max_v_lead;
    a_ = std::max(a_, 0.0);
  }
  return out;
}

void FlatControlLaw::notifyApplied(const Command& applied, const Command& proposed, double applied_accel) {
  if (std::fabs(applied.v - proposed.v) > 0.02) {
    // Continue from the applied speed AND its acceleration: restarting from a = 0 threw away the
    // compensator's acceleration every time the command was shaped, so the car fell behind a
    // speeding-up reference until it left the validity domain.
    const double ratio = model_->flatSpeedFromFront(1.0, applied.phi, 0.0);
    v_ = ratio * applied.v;
    a_ = ratio * applied_accel;
  }
  if (std::fabs(applied.phi - proposed.phi) > 0.01) phi_cmd_ = applied.phi;
}

}  // namespace bisnav
