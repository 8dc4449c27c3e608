#pragma once
// The command to the vehicle's low level: speed of the front-axle mid-point F (signed, m/s) and
// the front steering angle (rad). The rear axle follows phi_r = f(phi) in the drive electronics.
namespace bisnav {

struct Command {
  double v = 0.0;    // m/s, signed speed of F (negative = reverse)
  double phi = 0.0;  // rad, front steering angle target

  static Command stop(double phi_hold = 0.0) { return {0.0, phi_hold}; }
};

}  // namespace bisnav
