#pragma once
// Trajectory-tracking behaviour (TTB) with diagnosis variables (paper §4 formal scheme; tech-notes §4
// [DESIGN], verified in verify/ttb.py).
//
//   d_S(x, y) = exp(-1/2 ((x - y)/S)^2),   P([I_k = 1] | A, B_k) = d_{S_k(A, B_k)}(A, f_k(B_k))
//   P(V, Phi | errors, I = 1) proportional to  Pi_k P([I_k = 1] | V or Phi, B_k)
//
// Errors of the car's flat output H relative to the reference point H*(tau), in the car frame u_psi:
//   dx = (H* - H).u_psi (> 0: reference ahead), dy = (H* - H).u_psi_perp (> 0: to the left), dth = wrap(theta* - theta).
// Terms: speed vs dx   f = V_r + k_x dx                 S = s_x0 (1 + |dx|/0.5)
//        steer vs dy   f = clip(Phi_r + k_y dy)          S = s_y0 (1 + |dy|/0.5)   (same sign in reverse)
//        steer vs dth  f = clip(Phi_r + sgn(V_r) k_th dth) S = s_th0 (1 + |dth|/0.3) (flips in reverse)
//        reference     V_r (S = s_Vr), Phi_r (S = s_Phir)
// Each factor is Gaussian in V or in Phi, so the argmax is closed-form: the precision-weighted mean.
// Its argmax is the DESIRED command of the avoidance (sequential fusion, tech-notes §4 / fuse_cmp.py).
//
// V is the speed of F (the reference V_r = v_F of the plan), Phi the front steering. Not thread-safe
// only in the sense of being a value type; compute() is const and allocation-free.
#include <memory>

#include "navigation/core/command.hpp"
#include "navigation/core/trajectory.hpp"
#include "navigation/core/vehicle_state.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {

struct TtbOptions {
  double k_x = 0.5;      // 1/s
  double k_y = 0.6;      // rad/m
  double k_theta = 1.2;  // rad/rad
  double s_x0 = 0.10;    // m/s
  double s_y0 = 0.05;    // rad
  double s_th0 = 0.05;   // rad
  double s_vr = 0.30;    // m/s
  double s_phir = 0.15;  // rad
  double phi_max = 0.40; // rad, clip of the steering terms and the result
};

struct TtbErrors {
  double dx = 0.0, dy = 0.0, dtheta = 0.0;  // m, m, rad
};

// One diagnosis term: its target f(B), tolerance S(A, B), and the consistency P([I=1] | A, B) at the argmax.
struct TtbTerm {
  double target = 0.0, tolerance = 0.0, consistency = 0.0;
};

struct TtbDiagnosis {
  TtbErrors errors;
  TtbTerm speed, lateral, orientation, ref_speed, ref_steer;
  double consistency = 0.0;  // product of the five: 1 = every term satisfied
};

struct TtbOutput {
  Command command;       // (V, Phi) argmax
  TtbDiagnosis diagnosis;
};

class TrajectoryTrackingBehaviour {
 public:
  explicit TrajectoryTrackingBehaviour(const TtbOptions& options = {}) : opt_(options) {}

  // Closed form on given errors and reference command (the tech-notes unit-test vector).
  TtbOutput fromErrors(const TtbErrors& e, double v_ref, double phi_ref) const;

  // Errors of the measured state w.r.t. a trajectory sample, then fromErrors.
  static TtbErrors errors(const VehicleModel& model, const VehicleState& measured, const TrajectorySample& ref);
  TtbOutput compute(const VehicleModel& model, const VehicleState& measured, const TrajectorySample& ref) const;

  const TtbOptions& options() const { return opt_; }

 private:
  TtbOptions opt_;
};

}  // namespace bisnav
