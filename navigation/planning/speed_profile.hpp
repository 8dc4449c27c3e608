#pragma once
// Time parameterisation of a flat path (technical-notes §6.3, "regular parameterisation").
//
// Input: a densely sampled flat path (FlatPoint, s monotonic, dir = +-1 per sample; a change of dir
// is a cusp). Per same-direction segment: speed limit v_lim(s) = min(v_max(dir) * |v_H/v_F|,
// sqrt(a_lat / |kappa|), phi_rate_max * kappa'(phi) / |dkappa/ds|), forward-backward pass with a_max
// and v = 0 at both ends (cusps, start, goal; a moving start: see v_start below); then the speed-vs-time profile is smoothed by two
// moving averages (widths w1 = w2 = 2 a_max / j_max) which keeps |a| <= a_max, makes |jerk| <=
// 2 a_max / w = j_max and the time law s(t) C3 (y''' continuous, also across cusps where v = a = j
// = 0). Every limit is re-checked at every fine step; on a violation the speed limit is scaled down
// and the profile recomputed.
// Output samples at dt: flat output and derivatives (§2.5 formulas along s(t)), tau, kappa, state
// (VehicleModel::fromFlat), phi_dot, v = v_F, direction. Pure; thread-safe.
#include <vector>

#include "navigation/core/result.hpp"
#include "navigation/core/trajectory.hpp"
#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/planning/steering.hpp"

namespace bisnav {

struct SpeedLimits {
  double v_max = 2.0;          // m/s forward, front-axle speed v_F
  double v_reverse_max = 1.0;  // m/s reverse
  double a_max = 0.8;          // m/s^2, |dv_H/dt|
  double j_max = 2.0;          // m/s^3, |d2 v_H/dt2|
  double a_lat_max = 1.0;      // m/s^2, v_H^2 |kappa|
  double phi_rate_max = 0.6;   // rad/s
};

SpeedLimits speedLimitsFrom(const VehicleLimits& l);

// v_start: the car's speed v_F at the start (signed; a replan while driving). When the first segment goes
// that way the profile starts at |v_start| (capped by the segment's speed limit) with a = j = 0 instead
// of at rest, so the hand-over to the new plan is continuous in speed (issue 6 Deliver 5); otherwise,
// and with v_start = 0, the profile starts at rest.
Result<Trajectory> timeParameterise(const std::vector<FlatPoint>& path, const VehicleModel& model,
                                    const SpeedLimits& limits, double dt, double v_start = 0.0);

}  // namespace bisnav
