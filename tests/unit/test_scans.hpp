#pragma once
// Synthetic laser scans shared by the perception and avoidance tests: the CyCab's 180-degree front
// laser with 361 beams (0.5 deg), laser frame = vehicle frame.
#include <cmath>

#include "navigation/core/laser_scan.hpp"

namespace bisnav::test {

// Every beam without a return.
inline LaserScan emptyScan(double stamp) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / 360;
  s.ranges.assign(361, std::nanf(""));
  return s;
}

// A disc of radius 0.25 m (a pedestrian) at p, nothing else; no disc when p is not finite.
inline LaserScan scanWithDisc(const Vec2& p, double stamp) {
  LaserScan s = emptyScan(stamp);
  if (!std::isfinite(p.x())) return s;
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    const double a = s.angle(i);
    const Vec2 u(std::cos(a), std::sin(a));
    const double b = u.dot(p), c = p.squaredNorm() - 0.0625;
    const double disc = b * b - c;
    if (disc >= 0 && b > 0) s.ranges[i] = static_cast<float>(b - std::sqrt(disc));
  }
  return s;
}

}  // namespace bisnav::test
