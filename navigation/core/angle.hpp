#pragma once
// Angles: radians everywhere. wrapAngle maps to (-pi, pi].
#include <cmath>
#include <numbers>

namespace bisnav {

inline constexpr double kPi = std::numbers::pi;

inline double wrapAngle(double a) {
  if (a > -kPi && a <= kPi) return a;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

// Signed difference a - b wrapped to (-pi, pi].
inline double angleDiff(double a, double b) { return wrapAngle(a - b); }

inline double deg(double rad) { return rad * 180.0 / kPi; }
inline double rad(double deg) { return deg * kPi / 180.0; }

}  // namespace bisnav
