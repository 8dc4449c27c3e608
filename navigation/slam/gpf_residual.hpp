#pragma once
// Internal to the GPF (gpf_projection.cpp, gpf_global.cpp): residual and gradient of one
// pose-invariant constraint (tech-notes §5 steps 3-4). Pure, thread-safe.
#include <algorithm>
#include <cmath>

#include "navigation/core/pose2.hpp"

namespace bisnav::gpf_detail {

inline double orientedAngle(const Vec2& pa, const Vec2& pb, const Vec2& pc) {
  const Vec2 u = pb - pa, v = pc - pa;
  return std::atan2(u.x() * v.y() - u.y() * v.x(), u.dot(v));
}

// Distance |pa - pb| - m (pc == nullptr) or wrapped oriented angle at pa from pb to pc minus m (rad).
// When grad is non-null, writes d r / d p for a, b (and c).
inline double constraintResidual(const Vec2& pa, const Vec2& pb, const Vec2* pc, double m, Vec2* grad) {
  if (pc == nullptr) {
    const Vec2 d = pa - pb;
    const double dn = std::max(d.norm(), 1e-9);
    if (grad) {
      grad[0] = d / dn;
      grad[1] = -d / dn;
    }
    return d.norm() - m;
  }
  const Vec2 u = pb - pa, v = *pc - pa;
  if (grad) {
    grad[1] = Vec2(u.y(), -u.x()) / std::max(u.squaredNorm(), 1e-12);
    grad[2] = Vec2(-v.y(), v.x()) / std::max(v.squaredNorm(), 1e-12);
    grad[0] = -(grad[1] + grad[2]);
  }
  return angleDiff(orientedAngle(pa, pb, *pc), m);
}

}  // namespace bisnav::gpf_detail
