#pragma once
// Small exact 2-D primitives used by the simulator: ray/segment, ray/circle, point/segment
// distance, polygon distances and overlap. All in metres, map frame. Header-only, no state.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "navigation/core/pose2.hpp"

namespace bisnav::sim {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Ray o + t d (|d| = 1, t >= 0) against segment [a, b]: t of the hit, or kNoHit.
inline double raySegment(const Vec2& o, const Vec2& d, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double den = cross2(d, e);
  if (std::abs(den) < 1e-15) return kNoHit;  // parallel (grazing hits are not returns)
  const Vec2 ao = a - o;
  const double t = cross2(ao, e) / den;
  const double u = cross2(ao, d) / den;
  if (t < 0.0 || u < 0.0 || u > 1.0) return kNoHit;
  return t;
}

// Ray o + t d (|d| = 1) against the circle (c, r): the first t >= 0 on the boundary, or kNoHit.
// A ray starting inside the circle hits at t = 0 (the sensor is inside an obstacle).
inline double rayCircle(const Vec2& o, const Vec2& d, const Vec2& c, double r) {
  const Vec2 oc = o - c;
  const double b = oc.dot(d);
  const double cc = oc.squaredNorm() - r * r;
  if (cc <= 0.0) return 0.0;
  if (b > 0.0) return kNoHit;
  const double disc = b * b - cc;
  if (disc < 0.0) return kNoHit;
  return -b - std::sqrt(disc);
}

inline Vec2 closestOnSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double l2 = e.squaredNorm();
  if (l2 <= 0.0) return a;
  const double u = std::clamp((p - a).dot(e) / l2, 0.0, 1.0);
  return a + u * e;
}

inline double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  return (p - closestOnSegment(p, a, b)).norm();
}

inline bool segmentsIntersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on [p, q], given collinear
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  if (d1 == 0 && on(a, b, c)) return true;
  if (d2 == 0 && on(a, b, d)) return true;
  if (d3 == 0 && on(c, d, a)) return true;
  if (d4 == 0 && on(c, d, b)) return true;
  return false;
}

inline double segmentSegmentDistance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  if (segmentsIntersect(a, b, c, d)) return 0.0;
  return std::min({pointSegmentDistance(a, c, d), pointSegmentDistance(b, c, d), pointSegmentDistance(c, a, b),
                   pointSegmentDistance(d, a, b)});
}

// Even-odd rule; points on the boundary may go either way.
inline bool pointInPolygon(const Vec2& p, const std::vector<Vec2>& poly) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

// The point of a closed polygon's boundary nearest to p (p itself for an empty polygon).
inline Vec2 nearestOnPolygon(const Vec2& p, const std::vector<Vec2>& poly) {
  if (poly.empty()) return p;
  Vec2 best = poly.front();
  double d = kNoHit;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 q = closestOnSegment(p, poly[j], poly[i]);
    const double dq = (q - p).norm();
    if (dq < d) {
      d = dq;
      best = q;
    }
  }
  return best;
}

// Signed distance from p to a closed polygon's boundary: negative inside.
inline double pointPolygonSignedDistance(const Vec2& p, const std::vector<Vec2>& poly) {
  if (poly.empty()) return kNoHit;
  const double d = (nearestOnPolygon(p, poly) - p).norm();
  return pointInPolygon(p, poly) ? -d : d;
}

// Distance between two closed polygons, 0 when they overlap (one inside the other included).
inline double polygonPolygonDistance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  if (a.empty() || b.empty()) return kNoHit;
  if (pointInPolygon(a.front(), b) || pointInPolygon(b.front(), a)) return 0.0;
  double d = kNoHit;
  for (std::size_t i = 0, j = a.size() - 1; i < a.size(); j = i++)
    for (std::size_t k = 0, l = b.size() - 1; k < b.size(); l = k++) {
      d = std::min(d, segmentSegmentDistance(a[j], a[i], b[l], b[k]));
      if (d == 0.0) return 0.0;
    }
  return d;
}

// Distance from a closed polygon to a circle (<= 0 means contact; clamped at 0 is up to the caller).
inline double polygonCircleDistance(const std::vector<Vec2>& poly, const Vec2& c, double r) {
  return pointPolygonSignedDistance(c, poly) - r;
}

}  // namespace bisnav::sim
