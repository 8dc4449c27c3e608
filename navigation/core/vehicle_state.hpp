#pragma once
// The bi-steerable car's configuration and motion, in the map (world) frame.
//
// Reference point: R, the mid-point of the REAR axle (as TPCAP and ROS base_link). theta is the
// orientation of the segment R->F (F = mid-point of the front axle, at distance L ahead of R).
// phi is the FRONT steering angle relative to the body; the rear angle is phi_r = f(phi)
// (see navigation/kinematics/vehicle_model.hpp). v is the signed speed of F along theta+phi
// (negative = reverse), the speed that the low-level (v, phi) command sets.
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct VehicleState {
  double x = 0.0;      // m, R in the map frame
  double y = 0.0;      // m
  double theta = 0.0;  // rad, heading of R->F
  double phi = 0.0;    // rad, front steering angle
  double v = 0.0;      // m/s, signed speed of F

  Pose2 pose() const { return {x, y, theta}; }
};

}  // namespace bisnav
