#include "navigation/kinematics/vehicle_params.hpp"

namespace bisnav {

std::vector<Vec2> VehicleParams::rectangle(double wheelbase, double rear_overhang, double front_overhang,
                                           double width) {
  const double xr = -rear_overhang, xf = wheelbase + front_overhang, hw = 0.5 * width;
  return {Vec2(xr, -hw), Vec2(xf, -hw), Vec2(xf, hw), Vec2(xr, hw)};
}

VehicleParams cycabDefaults() {
  VehicleParams p;
  p.name = "cycab";
  p.wheelbase = 1.2;
  p.track_width = 0.9;
  p.coupling.kind = SteeringCoupling::Kind::kLinear;
  p.coupling.k = -1.0;
  // 1.9 m x 1.2 m body, axles centred (tech-notes §1, to be measured on the real car).
  p.footprint = VehicleParams::rectangle(1.2, 0.35, 0.35, 1.2);
  p.vehicle_from_laser = Pose2{1.55, 0.0, 0.0};
  return p;
}

}  // namespace bisnav
