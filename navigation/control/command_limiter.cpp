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

namespace {
// Largest |a| from which a ramp-down at j (planned with 0.8 j, so the last partial step stays within j)
// in steps of dt still lands within the speed gap |e|:  a^2/(2 j) + a dt/2 = |e|.
double landingAccel(double j, double dt, double mag) {
  const double jp = 0.8 * j;
  return 0.5 * (std::sqrt(jp * jp * dt * dt + 8.0 * jp * mag) - jp * dt);
}
}  // namespace

void CommandLimiter::predict(double measured_v) {
  if (!(servo_.tau_s > 0.0)) return;
  if (have_cmd_ && dt_prev_ > 0.0) {
    // The previous command v_ held for dt_prev_ through the first-order servo, saturated at a_max.
    const double k = 1.0 - std::exp(-dt_prev_ / servo_.tau_s);
    const double lim = table_.a_max * dt_prev_;
    const double dv = std::clamp((v_ - vp_) * k, -lim, lim);
    vp_ += dv;
    ap_ = dv / dt_prev_;
  }
  if (std::isfinite(measured_v) && dt_prev_ > 0.0) {
    const double c = servo_.correction_s > 0.0 ? std::min(1.0, dt_prev_ / servo_.correction_s) : 1.0;
    vp_ += c * (measured_v - vp_);
  }
}

void CommandLimiter::guard(double target, double v_prev, double dt, LimitedCommand& out) {
  if (!(servo_.tau_s > 0.0)) return;
  const double s = target > 0.0 ? 1.0 : (target < 0.0 ? -1.0 : 0.0);
  if (s == 0.0 || s * vp_ < 0.0) return;  // stopping, or still moving against the target's direction
  const double g = (1.0 - std::exp(-dt / servo_.tau_s)) / dt;  // tick-mean accel per m/s of command - speed
  const double a_cmd = g * s * (v_ - vp_);                     // what this command would do, along s
  // No landing bound here: the command itself never passes the target (the ramp above), so neither does
  // the car behind a first-order servo; a true-speed landing bound chopped the acceleration of a car
  // already close to a lowered target within one tick (uni_examples seed 2: true jerk -12 m/s^3).
  const double a_cap = std::min(table_.a_max, s * ap_ + table_.j_max * dt);
  if (a_cmd <= a_cap) return;
  double v = vp_ + s * a_cap / g;
  if (s * v < 0.0) v = 0.0;  // never through zero (the car is braking to a stop: let it)
  a_ = (v - v_prev) / dt;  // the command's own acceleration (the jerk bound's memory)
  v_ = v;
  out.flags |= kLimitServo;
}

void CommandLimiter::lead(double target, double v_prev, double dt, LimitedCommand& out) {
  if (!(servo_.tau_s > 0.0)) return;
  const double s = vp_ > 0.0 ? 1.0 : (vp_ < 0.0 ? -1.0 : 0.0);
  if (s == 0.0) return;
  // Share of j_brake_max planned for the car's deceleration: the rest is room for the model's error (the
  // sampled true jerk is held to j_brake_max).
  constexpr double kJerkShare = 0.8;
  const double g = (1.0 - std::exp(-dt / servo_.tau_s)) / dt;  // tick-mean accel per m/s of command - speed
  const double speed = s * vp_;                                 // > 0
  const double goal = s * target;                               // the target along the motion (0: stop)
  const double u = s * v_;                                      // the ramp's command along the motion
  if (!(goal < speed) || u <= 0.0) return;  // not slowing down, or the command already at / through zero
  const double a_lead = std::max(s * ap_ - kJerkShare * table_.j_brake_max * dt, -table_.a_brake_max);
  // Never below the previous output by more than a_brake_max dt: the lead shapes the drive's deceleration
  // within the table, it does not lift the command's own braking bound.
  const double floor = s * v_prev - table_.a_brake_max * dt;
  const double led = std::max({goal, 0.0, speed + a_lead / g, floor});
  if (led >= u) return;
  // The ramp continues from the led command (its own acceleration memory a_ is kept: no step of the
  // lead enters the jerk bound), so the output never jumps back up to a ramp that lagged above it.
  v_ = s * led;
  out.flags |= kLimitServo;
}

LimitedCommand CommandLimiter::apply(const Command& desired, double dt, double measured_v) {
  LimitedCommand out;
  if (!(dt > 0.0)) {
    out.command = {v_, phi_};
    return out;
  }
  predict(measured_v);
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
  // Largest a from which a ramp-down at j_lim in steps of dt still lands on the target (landingAccel).
  const double a_ramp = landingAccel(j_lim, dt, mag);
  double a_target = feasible ? mag / dt : std::min({mag / dt, a_lim, a_ramp});
  if (a_target < mag / dt) out.flags |= braking ? kLimitBrake : kLimitAccel;
  a_target = std::copysign(a_target, e);
  const double step = j_lim * dt;
  double a = std::clamp(a_target, a_ - step, a_ + step);
  if (a != a_target) out.flags |= kLimitJerk;
  if (a * e < 0.0 && std::fabs(a) > std::fabs(a_)) a = 0.0;  // never push away from the target
  if (std::fabs(a) * dt > mag) a = e / dt;                  // land exactly
  const double v_prev = v_;
  v_ += a * dt;
  a_ = a;
  // Never through zero against the target (a ramp still braking when the target rises again, e.g. from
  // a stop to a forward speed, kept falling at its acceleration memory: a reverse command for a forward
  // target). Stop at 0; the new direction's ramp starts from rest.
  if ((v_prev >= 0.0 && v_ < 0.0 && target >= 0.0) || (v_prev <= 0.0 && v_ > 0.0 && target <= 0.0)) {
    v_ = 0.0;
    a_ = 0.0;
  }
  // The car behind its speed servo: never faster than the vehicle's limits (the servo guard).
  guard(target, v_prev, dt, out);
  // Braking: lead the servo.
  lead(target, v_prev, dt, out);
  dt_prev_ = dt;
  have_cmd_ = true;
  // Steering bound and rate.
  const double pt = std::clamp(d.phi, -table_.phi_max, table_.phi_max);
  if (pt != d.phi) out.flags |= kLimitSteer;
  const double max_step = table_.phi_rate_max * dt;
  const double dp = std::clamp(pt - phi_, -max_step, max_step);
  if (dp != pt - phi_) out.flags |= kLimitSteerRate;
  phi_ += dp;
  out.command = {v_, phi_};
  out.accel = a_;
  return out;
}

}  // namespace bisnav
