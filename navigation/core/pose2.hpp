#pragma once
// A rigid 2-D transform / pose. Name instances by their frames: `map_from_vehicle` maps points
// given in the vehicle frame into the map frame (Cartographer convention).
#include <Eigen/Core>
#include <cmath>

#include "navigation/core/angle.hpp"

namespace bisnav {

using Vec2 = Eigen::Vector2d;

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;  // rad

  Vec2 translation() const { return {x, y}; }
  Vec2 heading() const { return {std::cos(theta), std::sin(theta)}; }

  // this ∘ other: frame chaining, a_from_c = a_from_b * b_from_c.
  Pose2 operator*(const Pose2& o) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, wrapAngle(theta + o.theta)};
  }
  Vec2 operator*(const Vec2& p) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  Pose2 inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {-c * x - s * y, s * x - c * y, wrapAngle(-theta)};
  }
};

}  // namespace bisnav
