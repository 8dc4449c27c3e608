#pragma once
// Flatness-based tracking law: endogenous dynamic feedback on the third derivative of the flat
// output H (paper §2.6; tech-notes §2.6, verified in verify/track_sym.py and track_gen.py).
//
//   y''' = y*''' - k2 (y'' - y*'') - k1 (y' - y*') - k0 (y - y*)     (per axis; error poles -p1, -p2, -p3)
//   y' = v T,  y'' = a T + v^2 kappa N   (T = (cos psi, sin psi), psi = theta + gamma(phi), N = T rotated +90°)
//   j = w.T + v^3 kappa^2,   sigma = (w.N - 3 a v kappa) / v^2      (j = dv/dt^2, sigma = dkappa/dt)
//   phi_dot_cmd = sigma / kappa'(phi);  v_F,cmd = frontSpeedFromFlat(v, phi, phi_dot_cmd)
//   compensator: v <- v + a dt, a <- a + j dt;  phi_cmd <- phi_cmd + phi_dot_cmd dt
//
// v (the compensator speed of H) is signed, and T is the FORWARD body direction, so reverse needs
// no special case. At cusps (|v| < v_min) sigma is singular: the feedback on phi is off (sigma = 0) and
// only the longitudinal part j = w.T is kept, so the car stops and changes direction with the reference;
// between v_min and v_regular the steering authority fades continuously (sigma = num v^2 / v_regular^4) so
// that the 1/v^2 gain does not saturate the steering just before and after the cusp. With reference
// steering (FlatReference::has_steering) the faded part is replaced by following phi*, phi'* (see
// FlatLawOptions::steer_follow_gain).
//
// The measured state is the localisation estimate (R pose, phi measured). The law is re-initialised
// (reset) whenever it takes over: v from the measured front speed converted to v_H, a = 0, phi_cmd =
// measured phi. Frames: map. Units: SI. Not thread-safe (one instance per control loop); no allocation.
#include <memory>

#include "navigation/core/command.hpp"
#include "navigation/core/trajectory.hpp"
#include "navigation/core/vehicle_state.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {

struct FlatLawGains {
  double k0 = 1.0, k1 = 3.0, k2 = 3.0;
  // From three error poles -p1, -p2, -p3 (p > 0, 1/s): k2 = sum, k1 = pairwise sum, k0 = product.
  static FlatLawGains fromPoles(double p1, double p2, double p3);
};

struct FlatLawOptions {
  FlatLawGains gains;        // default: triple pole at -1 1/s
  double v_min = 0.05;       // m/s, |v_H| below which sigma = 0 (cusp handling)
  double v_regular = 0.25;   // m/s, below it sigma = num v^2 / v_regular^4 instead of num / v^2
  double max_phi_lead = 0.15;// rad, |phi_cmd - phi_measured| bound (servo lag anti-windup)
  // Steering lead (design addition): a first-order servo with time constant tau lags a ramp by
  // tau x rate, so the command is sent as phi_cmd + steer_lead_s phi'_cmd. 0 = off; set it to the
  // identified servo time constant. (Session 3 measured the same lead on the speed as worse, 8 cm
  // lateral rms; session 5, with the flat-mode time control, measures it better: speed_lead_s.)
  double steer_lead_s = 0.0;
  // Speed lead (session 5): command v_F from v_H + speed_lead_s a (a first-order speed servo of time
  // constant tau lags the compensator's ramp by tau a; the car was 0.1 m/s too fast into a cusp, on the
  // arc at the steering limit, exec_static seed 6). 0 = off; needs the identified servo constant.
  // exec_static with 0.3 s, 20 seeds: heading rms 2.07° -> 1.85° but seed 14 worse (lateral rms 10 cm)
  // and 2/20 runs over the jerk check (docs/execution.md, session 5): not set by the runner/driver.
  // Session 5b: with the static relief of 8 m (the avoidance no longer pushes on mapped cars) the lead is
  // the remedy of the cusp heading error: without it the car stops tau v0 (0.20 m) past a cusp reached
  // on an arc and waits there 8-9° off (40-58 % of heading^2, seeds 5/6/19); 0.3 s: 20/20 seeds meet
  // every static target (heading rms mean 1.74° -> 0.82°). Driver key: /tmp/for-lead-tracking.patch.
  double speed_lead_s = 0.0;
  double max_v_lead = 0.0;   // m/s, |v_H - measured v_H| bound (speed anti-windup); 0 = off (the plain
                             // §2.6 law); the mission runner uses 0.3
  // Low-speed steering (session 5, design addition to the §2.6 cusp rule): with a reference that has
  // steering, below v_regular phi' = f phi'_law + (1 - f) (phi'* + steer_follow_gain (phi* - phi_cmd)),
  // f = (|v|/v_regular)^4 (0 below v_min; f phi'_law is the former faded sigma). Around a cusp the
  // plan turns the wheels while crawling (exec_static seed 3: phi* +0.27 -> -0.28 rad within 2 s at
  // |v*| <= 0.22 m/s); the former law kept the arrival steering there, left the cusp with the wrong
  // curvature and built a 7-8° heading error. 1/s; 0 = the former law.
  double steer_follow_gain = 2.0;
};

// The flat reference at one instant (derivatives of H* w.r.t. time), plus the reference steering
// (phi*, phi'*) the planner derived from them: used at low speed (|v| < v_regular, around cusps), where
// the inverse 1/v^2 is faded out and the steering instead follows the plan's own steering (below).
struct FlatReference {
  Vec2 y = Vec2::Zero(), dy = Vec2::Zero(), ddy = Vec2::Zero(), dddy = Vec2::Zero();
  double phi = 0.0;           // rad, reference steering
  double phi_dot = 0.0;       // rad/s, reference steering rate
  bool has_steering = false;  // phi / phi_dot are set (fromSample); false: the former law (sigma fades to 0)
  static FlatReference fromSample(const TrajectorySample& s) {
    return {s.y, s.dy, s.ddy, s.dddy, s.state.phi, s.phi_dot, true};
  }
};

struct FlatLawOutput {
  Command command;            // (v_F, phi target)
  double phi_dot = 0.0;       // rad/s, phi'_cmd
  double j = 0.0;             // m/s^3
  double sigma = 0.0;         // 1/(m s), d kappa / dt
  Vec2 w = Vec2::Zero();      // m/s^3, the linearised input
  Vec2 h = Vec2::Zero();      // m, flat output of the measured state
  double kappa = 0.0;         // 1/m, at the measured phi
  Vec2 error = Vec2::Zero();  // m, y - y*
  bool cusp = false;          // |v| < v_min: steering frozen
};

class FlatControlLaw {
 public:
  FlatControlLaw(std::shared_ptr<const VehicleModel> model, const FlatLawOptions& options = {});

  // Re-initialise the compensator from the measured state (v = measured v_F converted to v_H, a = 0).
  void reset(const VehicleState& measured);
  // Same, with an explicit compensator (tests, hand-over from another controller).
  void reset(const VehicleState& measured, double v_flat, double accel);

  // Evaluate the law at the measured state and advance the compensator by dt (s).
  FlatLawOutput update(const VehicleState& measured, const FlatReference& ref, double dt);

  // Re-synchronise the compensator with an applied command that differs from the law's (v by > 2 cm/s,
  // phi by > 0.01 rad). NOT called by the mission runner any more: after a proportional perturbation
  // (the avoidance scales V by ~0.95 and shifts Phi) the next proposal starts from the perturbed value
  // and is perturbed again, so the compensator collapsed geometrically (flat law leaving its domain at
  // every slow-down / turn near obstacles). The runner relies on the measured-state anti-windup
  // (max_v_lead, max_phi_lead) and the selector instead.
  // applied_accel: dv_F/dt of the applied command this tick (the limiter's), m/s^2.
  void notifyApplied(const Command& applied, const Command& proposed, double applied_accel = 0.0);

  double compensatorSpeed() const { return v_; }
  double compensatorAccel() const { return a_; }
  const FlatLawOptions& options() const { return opt_; }

 private:
  std::shared_ptr<const VehicleModel> model_;
  FlatLawOptions opt_;
  double v_ = 0.0;        // m/s, v_H
  double a_ = 0.0;        // m/s^2
  double phi_cmd_ = 0.0;  // rad
};

}  // namespace bisnav
