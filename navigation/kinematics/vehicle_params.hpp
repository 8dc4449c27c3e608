#pragma once
// Parameters of a bi-steerable car. Frames: body frame of the kinematics note (R, the rear-axle
// mid-point, at the origin; F, the front-axle mid-point, at (L, 0); x forward, y left). SI units.
#include <string>
#include <vector>

#include "navigation/core/pose2.hpp"

namespace bisnav {

// Rear steering as a function of front steering, phi_r = f(phi); f(0) = 0, f odd, f(phi) < phi.
struct SteeringCoupling {
  enum class Kind { kLinear, kTable };
  Kind kind = Kind::kLinear;
  double k = -1.0;                // kLinear: f(phi) = k phi, k in [-1, 1). -1 = symmetric (CyCab), 0 = ordinary car
  std::vector<double> table_phi;       // kTable: front angles, strictly increasing, >= 0 (odd extension)
  std::vector<double> table_phi_rear;  // kTable: rear angles, monotonic, first pair (0, 0)
};

struct VehicleLimits {
  double phi_max = 0.35;          // rad, |phi| <= phi_max
  double phi_rate_max = 0.6;      // rad/s, |phi_dot|
  double v_max = 2.0;             // m/s forward
  double v_reverse_max = 1.0;     // m/s reverse (magnitude)
  double a_max = 0.8;             // m/s^2, |dv/dt|
  double j_max = 2.0;             // m/s^3, |d2v/dt2|
  double a_lat_max = 1.0;         // m/s^2, v^2 |kappa|
};

struct VehicleParams {
  std::string name = "cycab";
  double wheelbase = 1.2;         // m, L = |RF|
  double track_width = 0.9;       // m, rear wheel track (odometry)
  SteeringCoupling coupling;
  VehicleLimits limits;
  std::vector<Vec2> footprint;    // body-frame polygon (counter-clockwise), m
  Pose2 vehicle_from_laser{1.55, 0.0, 0.0};  // laser on the front bumper

  // Rectangle footprint from overhangs (m behind R / ahead of F) and width.
  static std::vector<Vec2> rectangle(double wheelbase, double rear_overhang, double front_overhang, double width);
};

// The footprint's bounding box in the frame of R (m): x from x_min (rear, <= 0) to x_max (front),
// |y| <= half_width. The one definition of the car's extents used by the runtime guards (blind zone,
// governor, crowd creep) and the replan obstacle grid.
struct FootprintBox {
  double x_min = 0.0, x_max = 0.0, half_width = 0.0;
  static FootprintBox of(const std::vector<Vec2>& polygon);
};

// The default CyCab-class car (L = 1.2 m, 1.9 m x 1.2 m, symmetric steering k = -1).
VehicleParams cycabDefaults();

}  // namespace bisnav
