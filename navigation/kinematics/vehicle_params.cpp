#include "navigation/kinematics/vehicle_params.hpp"

#include <algorithm>
#include <cmath>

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

FootprintBox FootprintBox::of(const std::vector<Vec2>& polygon) {
  FootprintBox b;
  for (const Vec2& c : polygon) {
    b.x_min = std::min(b.x_min, c.x());
    b.x_max = std::max(b.x_max, c.x());
    b.half_width = std::max(b.half_width, std::fabs(c.y()));
  }
  return b;
}

}  // namespace bisnav
