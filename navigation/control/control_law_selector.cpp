#include "navigation/control/control_law_selector.hpp"

#include <algorithm>
#include <cmath>

#include "navigation/control/trajectory_reference.hpp"

namespace bisnav {

std::string_view controlModeName(ControlMode m) {
  switch (m) {
    case ControlMode::kFlat: return "flat";
    case ControlMode::kTtb: return "ttb";
    case ControlMode::kFrozen: return "frozen";
  }
  return "?";
}

std::string_view switchReasonName(SwitchReason r) {
  switch (r) {
    case SwitchReason::kNone: return "none";
    case SwitchReason::kStart: return "start";
    case SwitchReason::kDistanceOut: return "distance_out_of_domain";
    case SwitchReason::kHeadingOut: return "heading_out_of_domain";
    case SwitchReason::kBackInDomain: return "back_in_domain";
    case SwitchReason::kTooFarBehind: return "too_far_behind";
    case SwitchReason::kCaughtUp: return "caught_up";
  }
  return "?";
}

void ControlLawSelector::start(double tau0) {
  started_ = true;
  fresh_ = true;
  tau_ = std::max(0.0, tau0);
  t_ = 0.0;
  inside_for_ = 0.0;
}

void ControlLawSelector::switchTo(ControlMode m, SwitchReason r, SelectorOutput& out) {
  if (m == ControlMode::kFlat && mode_ != ControlMode::kFlat) out.reinit_flat = true;
  if (m == ControlMode::kFrozen) frozen_since_ = t_;
  out.switched = out.switched || m != mode_;
  mode_ = m;
  last_reason_ = r;
  last_switch_t_ = t_;
  inside_for_ = 0.0;
}

SelectorOutput ControlLawSelector::update(const VehicleModel& model, const Trajectory& tr, const VehicleState& m,
                                          double dt) {
  SelectorOutput out;
  if (!started_) start(0.0);
  const double duration = tr.duration();
  tau_ = std::min(tau_, duration);
  out.reference = sampleAt(tr, tau_);
  out.errors = TrajectoryTrackingBehaviour::errors(model, m, out.reference);
  out.dist = (out.reference.y - model.flatPoint(m)).norm();
  const double dist = out.dist, dth = std::fabs(out.errors.dtheta), dx = out.errors.dx;
  const bool outside = dist > opt_.flat_dist_out || dth > opt_.flat_heading_out;
  const bool inside = dist < opt_.flat_dist_in && dth < opt_.flat_heading_in;

  if (fresh_) {
    fresh_ = false;
    const ControlMode first = (opt_.start_in_flat && !outside) ? ControlMode::kFlat : ControlMode::kTtb;
    mode_ = first == ControlMode::kFlat ? ControlMode::kTtb : ControlMode::kFlat;  // force a switch record
    switchTo(first, SwitchReason::kStart, out);
    out.reinit_flat = first == ControlMode::kFlat;
  } else {
    switch (mode_) {
      case ControlMode::kFlat:
        if (outside) switchTo(ControlMode::kTtb, dist > opt_.flat_dist_out ? SwitchReason::kDistanceOut : SwitchReason::kHeadingOut, out);
        break;
      case ControlMode::kTtb:
        if (dx > opt_.freeze_lag_out) {
          switchTo(ControlMode::kFrozen, SwitchReason::kTooFarBehind, out);
        } else if (inside) {
          inside_for_ += dt;
          if (inside_for_ >= opt_.min_dwell_s - 1e-9) switchTo(ControlMode::kFlat, SwitchReason::kBackInDomain, out);
        } else {
          inside_for_ = 0.0;
        }
        break;
      case ControlMode::kFrozen:
        if (dx < opt_.freeze_lag_in) switchTo(ControlMode::kTtb, SwitchReason::kCaughtUp, out);
        break;
    }
  }
  // Time control.
  double rate = 1.0;
  if (mode_ == ControlMode::kFlat && opt_.flat_time_control_lag > 0.0) {
    rate = std::clamp(1.0 - std::max(dx - opt_.flat_time_control_dead, 0.0) / opt_.flat_time_control_lag, 0.0, 1.0);
    if (rate < 1.0) {
      TrajectorySample& r = out.reference;
      r.dy *= rate;
      r.ddy *= rate * rate;
      r.dddy *= rate * rate * rate;
      r.state.v *= rate;
      r.phi_dot *= rate;
    }
  }
  if (mode_ == ControlMode::kTtb) rate = std::clamp(1.0 - std::max(dx, 0.0) / opt_.time_control_lag, 0.0, 1.0);
  if (mode_ == ControlMode::kFrozen) rate = 0.0;
  tau_ = std::min(tau_ + rate * dt, duration);
  t_ += dt;
  out.mode = mode_;
  out.tau = tau_;
  out.tau_rate = rate;
  out.last_reason = last_reason_;
  out.last_switch_t = last_switch_t_;
  out.frozen_for_s = mode_ == ControlMode::kFrozen ? t_ - frozen_since_ : 0.0;
  return out;
}

}  // namespace bisnav
