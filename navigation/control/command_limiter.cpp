#include "navigation/control/command_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

CommandLimitTable limitTableFrom(const VehicleLimits& l) {
  CommandLimitTable t;
  t.v_max = l.v_max;
  t.v_reverse_max = l.v_reverse_max;
  t.a_max = l.a_max;
  t.a_brake_max = std::max(2.5 * l.a_max, 1.5);
  t.j_max = l.j_max;
  t.j_brake_max = 5.0 * l.j_max;
  t.phi_max = l.phi_max;
  t.phi_rate_max = l.phi_rate_max;
  return t;
}

LimitedCommand CommandLimiter::apply(const Command& desired, double dt) {
  LimitedCommand out;
  if (!(dt > 0.0)) {
    out.command = {v_, phi_};
    return out;
  }
  Command d = desired;
  if (!std::isfinite(d.v) || !std::isfinite(d.phi)) {
    out.flags |= kLimitInvalidInput;
    d = Command::stop(std::isfinite(phi_) ? phi_ : 0.0);
  }
  // Speed bound.
  const double vt = std::clamp(d.v, -table_.v_reverse_max, table_.v_max);
  if (vt != d.v) out.flags |= kLimitSpeed;
  // Longitudinal: a jerk-limited approach to the target speed (the acceleration can still be brought back
  // to 0 before the target is reached). Speeding up uses (a_max, j_max); slowing down (|v| decreasing, or
  // braking to zero before a direction change) uses (a_brake_max, j_brake_max), so braking is never slow.
  const bool reversal = (v_ > 0.0 && vt < 0.0) || (v_ < 0.0 && vt > 0.0);
  const double target = reversal ? 0.0 : vt;  // through zero: stop first, the new direction follows
  const double e = target - v_;
  const bool braking = reversal || (v_ > 0.0 && e < 0.0) || (v_ < 0.0 && e > 0.0);
  const double a_lim = braking ? table_.a_brake_max : table_.a_max;
  const double j_lim = braking ? table_.j_brake_max : table_.j_max;
  const double mag = std::fabs(e);
  // A command sequence that already respects the limits passes unchanged: the speed step this tick
  // needs |a| <= a_lim and |a - a_prev| <= j_lim dt. (The landing ramp below is for step targets, e.g.
  // an avoidance stop; applied to a smooth ramp it made the output lag the input by ~0.06 m/s at
  // 0.4 m/s^2, which desynchronised the flat law's compensator every tick.)
  // The input's own acceleration (a_in) must also be reachable from a_need next tick, otherwise landing on
  // a step target at a_need would need a jerk of a_need / dt right after.
  const double a_need = e / dt;
  const double a_in = have_input_ ? (target - v_in_) / dt : 0.0;
  const bool feasible = std::fabs(a_need) <= a_lim && std::fabs(a_need - a_) <= j_lim * dt + 1e-12 &&
                        std::fabs(a_in - a_need) <= j_lim * dt + 1e-12;
  v_in_ = target;
  have_input_ = true;
  // Largest a from which a ramp-down at j_lim in steps of dt still lands on the target:
  // a^2/(2 j) + a dt/2 = |e|  ->  a = (sqrt(j^2 dt^2 + 8 j |e|) - j dt) / 2, planned with 0.8 j so that
  // the last (partial) step of the ramp stays within j as well.
  const double jp = 0.8 * j_lim;
  const double a_ramp = 0.5 * (std::sqrt(jp * jp * dt * dt + 8.0 * jp * mag) - jp * dt);
  double a_target = feasible ? mag / dt : std::min({mag / dt, a_lim, a_ramp});
  if (a_target < mag / dt) out.flags |= braking ? kLimitBrake : kLimitAccel;
  a_target = std::copysign(a_target, e);
  const double step = j_lim * dt;
  double a = std::clamp(a_target, a_ - step, a_ + step);
  if (a != a_target) out.flags |= kLimitJerk;
  if (a * e < 0.0 && std::fabs(a) > std::fabs(a_)) a = 0.0;  // never push away from the target
  if (std::fabs(a) * dt > mag) a = e / dt;                  // land exactly
  v_ += a * dt;
  a_ = a;
  // Steering bound and rate.
  const double pt = std::clamp(d.phi, -table_.phi_max, table_.phi_max);
  if (pt != d.phi) out.flags |= kLimitSteer;
  const double max_step = table_.phi_rate_max * dt;
  const double dp = std::clamp(pt - phi_, -max_step, max_step);
  if (dp != pt - phi_) out.flags |= kLimitSteerRate;
  phi_ += dp;
  out.command = {v_, phi_};
  out.accel = a;
  return out;
}

}  // namespace bisnav
