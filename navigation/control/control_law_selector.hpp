#pragma once
// Control-law selector (multiplexer) with time control (paper §4, Fig. 10; tech-notes §4).
//
// Modes:   kFlat    - the flat law (FlatControlLaw) inside its validity domain;
//          kTtb     - the trajectory-tracking behaviour outside it;
//          kFrozen  - TTB towards a FROZEN nominal position when the car is too far behind.
// Every boundary has hysteresis (leave at the outer bound, come back only inside the inner bound
// for at least min_dwell_s), so an error hovering at a boundary does not chatter:
//   flat -> ttb     dist > flat_dist_out (1 m)  or |dtheta| > flat_heading_out (15°)
//   ttb  -> flat    dist < flat_dist_in and |dtheta| < flat_heading_in, for min_dwell_s
//   ttb  -> frozen  dx > freeze_lag_out (car behind the nominal point)
//   frozen -> ttb   dx < freeze_lag_in (the car has come close to the frozen point)
// dist = |H* - H|, dx/dtheta as in TrajectoryTrackingBehaviour (dx > 0: the reference is ahead).
//
// Time control: the selector owns the nominal time tau of the trajectory.
//   flat: tau' = clip(1 - max(dx - flat_time_control_dead, 0)/flat_time_control_lag, 0, 1)
//         (session 5, design addition; tech-notes §4 gives tau' for the avoidance slow-down without
//         restricting it to the TTB), and the reference handed to the flat law is TIME-SCALED:
//         dy* <- tau' dy*, ddy* <- tau'^2 ddy*, dddy* <- tau'^3 dddy*, v*, phi'* <- tau' (v*, phi'*)
//         (the derivatives of y*(tau(t)) with tau'' neglected), so the law tracks a consistent
//         slowed reference instead of a point running away from a car the avoidance holds back
//         (before: dx grew to the 1 m bound -> TTB for 11-24 s, exec_static seeds 2/3);
//   ttb:  tau' = clip(1 - max(dx, 0)/time_control_lag, 0, 1) (reference not scaled: the TTB's own terms);
//   frozen: tau' = 0.
// So after an avoidance slow-down the reference waits for the car instead of running away, and the
// car catches up without a speed burst. tau never exceeds the trajectory duration.
//
// Each update returns the mode, whether the flat law must be re-initialised (it just took over), the
// reason of the last switch and the reference sample at tau. Value type, no allocation, not thread-safe.
#include <cstdint>
#include <string_view>

#include "navigation/control/trajectory_tracking_behaviour.hpp"
#include "navigation/core/trajectory.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {

enum class ControlMode : std::uint8_t { kFlat, kTtb, kFrozen };
std::string_view controlModeName(ControlMode m);

enum class SwitchReason : std::uint8_t {
  kNone,            // no switch yet
  kStart,           // new trajectory
  kDistanceOut,     // flat -> ttb: distance beyond the validity domain
  kHeadingOut,      // flat -> ttb: heading error beyond the validity domain
  kBackInDomain,    // ttb -> flat
  kTooFarBehind,    // ttb -> frozen
  kCaughtUp,        // frozen -> ttb
};
std::string_view switchReasonName(SwitchReason r);

struct SelectorOptions {
  double flat_dist_out = 1.0;        // m
  double flat_dist_in = 0.5;         // m
  double flat_heading_out = 0.2617993877991494;  // rad (15°)
  double flat_heading_in = 0.1308996938995747;   // rad (7.5°)
  double freeze_lag_out = 2.0;       // m, dx beyond which the nominal point freezes
  double freeze_lag_in = 0.6;        // m
  double time_control_lag = 2.5;     // m, dx at which tau' reaches 0 in ttb mode
  // Flat-mode time control: tau' = 1 up to dx = dead, 0 at dx = dead + lag (kept inside flat_dist_out
  // so a car held back by the avoidance does not leave the domain longitudinally). lag <= 0: off (tau' = 1).
  double flat_time_control_dead = 0.1;  // m
  double flat_time_control_lag = 0.4;   // m
  double min_dwell_s = 0.5;          // s inside the inner bound before going back to flat
  bool start_in_flat = true;         // a fresh plan starts at the current state: flat if inside the domain
};

struct SelectorOutput {
  ControlMode mode = ControlMode::kFlat;
  bool reinit_flat = false;          // the flat law takes over this tick: reset it
  bool switched = false;             // the mode changed this tick
  SwitchReason last_reason = SwitchReason::kNone;
  double last_switch_t = 0.0;        // s, selector time of the last switch
  double tau = 0.0;                  // s, nominal time after this tick's advance
  double tau_rate = 1.0;             // tau'
  double dist = 0.0;                 // m, |H* - H| at the reference used this tick
  TtbErrors errors;                  // errors w.r.t. the reference used this tick
  double frozen_for_s = 0.0;         // s spent in kFrozen since it was entered (0 otherwise)
  TrajectorySample reference;        // the reference at tau (before the advance), used by the laws this tick
                                     // (flat mode: time-scaled by tau_rate, see above; state pose/phi untouched)
};

class ControlLawSelector {
 public:
  explicit ControlLawSelector(const SelectorOptions& options = {}) : opt_(options) {}

  // Start following a (new) trajectory from nominal time tau0 (a replan hands over with tau0 = 0).
  void start(double tau0 = 0.0);
  // One tick of duration dt at the measured state.
  SelectorOutput update(const VehicleModel& model, const Trajectory& trajectory, const VehicleState& measured, double dt);

  ControlMode mode() const { return mode_; }
  double tau() const { return tau_; }
  SwitchReason lastReason() const { return last_reason_; }
  const SelectorOptions& options() const { return opt_; }

 private:
  void switchTo(ControlMode m, SwitchReason r, SelectorOutput& out);

  SelectorOptions opt_;
  ControlMode mode_ = ControlMode::kFlat;
  bool started_ = false;
  bool fresh_ = true;
  double tau_ = 0.0;
  double t_ = 0.0;            // s, time since start()
  double inside_for_ = 0.0;   // s inside the inner flat bound (ttb mode)
  double frozen_since_ = 0.0;
  SwitchReason last_reason_ = SwitchReason::kNone;
  double last_switch_t_ = 0.0;
};

}  // namespace bisnav
