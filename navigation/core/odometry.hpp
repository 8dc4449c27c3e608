#pragma once
// What a CyCab-class car measures: the rear wheel speeds and the front steering angle.
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct OdometrySample {
  double stamp = 0.0;          // s
  double v_rear_left = 0.0;    // m/s, signed wheel speed
  double v_rear_right = 0.0;   // m/s
  double phi = 0.0;            // rad, measured front steering angle
  // Mean rear-wheel speed = speed of R (see the kinematics note §2.2).
  double vRear() const { return 0.5 * (v_rear_left + v_rear_right); }
};

// Dead-reckoned pose of R in the odometry frame, as the driver integrates it.
struct OdometryPose {
  double stamp = 0.0;
  Pose2 odom_from_vehicle;
  double distance = 0.0;  // m, travelled (absolute)
};

}  // namespace bisnav
