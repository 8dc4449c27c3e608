#pragma once
// The bi-steerable car model and its flat output (tech-notes §2; paper §2.3-2.6).
//
// Kinematics with reference point F (front-axle mid-point, speed v along theta+phi):
//   x_F' = v cos(theta+phi), y_F' = v sin(theta+phi), theta' = v sin(phi - f) / (L cos f), phi' = omega.
// The flat output is the body-attached point H(phi) = F + P(phi) u_theta + Q(phi) u_theta_perp on the
// involute of the ICR locus (§2.3): its velocity has heading theta + gamma(phi) and its path has
// curvature kappa(phi). For f = -phi, H is the mid-point M of RF and kappa = 2 tan(phi) / L.
//
// Thread-safety: immutable after create(); every method is const and may be called from any thread.
#include <array>
#include <memory>
#include <vector>

#include "navigation/core/result.hpp"
#include "navigation/core/vehicle_state.hpp"
#include "navigation/kinematics/vehicle_params.hpp"

namespace bisnav {

// Flat geometry at one front steering angle, in the body frame.
struct FlatGeometry {
  double P = 0.0;       // m, along u_theta from F
  double Q = 0.0;       // m, along u_theta_perp from F
  double gamma = 0.0;   // rad, heading of H's velocity relative to theta
  double kappa = 0.0;   // 1/m, signed path curvature of H (forward motion)
  double dkappa = 0.0;  // d kappa / d phi (1/m/rad), > 0
  double dgamma = 0.0;  // d gamma / d phi
};

// Flat configuration q = (x_H, y_H, tau, kappa), tau = theta + gamma(phi).
struct FlatConfig {
  double x = 0.0, y = 0.0, tau = 0.0, kappa = 0.0;
};

// State and controls recovered from the flat output and its derivatives (§2.5).
struct FlatRecovery {
  VehicleState state;   // R pose, phi, v = v_F (signed)
  double v_flat = 0.0;  // signed speed of H
  double accel = 0.0;   // d v_flat / dt
  double kappa = 0.0;
  double dkappa_dt = 0.0;
  double phi_dot = 0.0;
};

class VehicleModel {
 public:
  // Validates the parameters (names the bad one) and precomputes the flat-geometry table.
  static Result<std::shared_ptr<const VehicleModel>> create(const VehicleParams& params);

  const VehicleParams& params() const { return params_; }
  double wheelbase() const { return params_.wheelbase; }

  // Rear steering phi_r = f(phi) and its first two derivatives.
  double rearSteer(double phi) const;
  double rearSteerDerivative(double phi) const;

  // Instantaneous centre of rotation in the body frame (R at origin). Not finite at phi = 0.
  Vec2 icr(double phi) const;
  // x of the ICR asymptote for phi -> 0: -L f'(0) / (1 - f'(0)).
  double icrAsymptoteX() const;

  // Flat geometry: table lookup (cubic interpolation, <= 1e-9 relative error), and the direct
  // evaluation by adaptive Gauss-Kronrod quadrature that the table is built from.
  FlatGeometry flat(double phi) const;
  FlatGeometry flatExact(double phi) const;
  Vec2 flatPointBody(double phi) const;  // H in the body frame = (L + P, Q)

  // Inverse of kappa(phi) (kappa is strictly increasing). Clamped to [-phi_max, phi_max].
  double phiFromKappa(double kappa) const;
  double kappaMax() const { return kappa_max_; }

  // Exact propagation of a (v_F, phi_dot) command held for dt (phi is clamped to +-phi_max;
  // constant steering gives an exact arc about the ICR, otherwise RK4 sub-steps of <= 0.01 rad).
  VehicleState step(const VehicleState& s, double v, double phi_dot, double dt) const;

  // State <-> flat configuration. fromFlat inverts toFlat exactly (phi from kappa).
  FlatConfig toFlat(const VehicleState& s) const;
  VehicleState fromFlat(const FlatConfig& q) const;
  Vec2 flatPoint(const VehicleState& s) const;

  // Flat speed v_H (signed, along theta+gamma) <-> front-axle speed v_F (tech-notes §2.3).
  double frontSpeedFromFlat(double v_flat, double phi, double phi_dot) const;
  double flatSpeedFromFront(double v_front, double phi, double phi_dot) const;

  // §2.5: state and controls from y, y', y'', y''' of H (direction = +1 forward, -1 reverse).
  FlatRecovery fromFlatDerivatives(const Vec2& y, const Vec2& dy, const Vec2& ddy, const Vec2& dddy,
                                   int direction) const;

  // Footprint polygon placed at the pose of R.
  std::vector<Vec2> footprintAt(const Pose2& map_from_vehicle) const;

 private:
  explicit VehicleModel(VehicleParams p);
  void buildTable();
  FlatGeometry interpolate(double phi_abs) const;

  VehicleParams params_;
  bool symmetric_ = false;  // linear k = -1: closed form
  bool standard_ = false;   // linear k = 0: closed form
  double kappa_max_ = 0.0;
  // Table over phi in [0, phi_max + margin], odd/even extension to negative phi.
  double table_step_ = 0.001;
  std::vector<std::array<double, 6>> table_;  // P, Q, gamma, kappa, dkappa, dgamma
  // Natural cubic spline of the calibrated coupling (kTable).
  std::vector<double> spline_m_;  // second derivatives at the knots
};

}  // namespace bisnav
