// Flat steering method, technical-notes §6.2 (after verify/flic.py).
#include "navigation/planning/steering.hpp"

#include <algorithm>
#include <cmath>

#include "navigation/core/angle.hpp"

namespace bisnav {
namespace {

constexpr double kKappaEps = 1e-9;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// alpha(u) = 10u^3 - 15u^4 + 6u^5 and its derivatives up to order 3.
void alpha(double u, double a[4]) {
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  a[0] = 10 * u3 - 15 * u4 + 6 * u5;
  a[1] = 30 * u2 - 60 * u3 + 30 * u4;
  a[2] = 60 * u - 180 * u2 + 120 * u3;
  a[3] = 60 - 360 * u + 360 * u2;
}

}  // namespace

CurveDerivatives canonicalCurve(const FlatConfig& q, double s) {
  CurveDerivatives c;
  const double k = q.kappa;
  if (std::abs(k) > kKappaEps) {
    const double S = std::sin(q.tau + k * s), C = std::cos(q.tau + k * s);
    c.p = Vec2(q.x + (S - std::sin(q.tau)) / k, q.y - (C - std::cos(q.tau)) / k);
    c.d1 = Vec2(C, S);
    c.d2 = Vec2(-k * S, k * C);
    c.d3 = Vec2(-k * k * C, -k * k * S);
  } else {
    const double S = std::sin(q.tau), C = std::cos(q.tau);
    c.p = Vec2(q.x + s * C, q.y + s * S);
    c.d1 = Vec2(C, S);
    c.d2 = Vec2::Zero();
    c.d3 = Vec2::Zero();
  }
  return c;
}

double flatV2(const FlatConfig& q1, const FlatConfig& q2) {
  const double t = q1.tau, k = q1.kappa;
  if (std::abs(k) > kKappaEps) {
    const Vec2 o1m1(std::sin(t) / k, -std::cos(t) / k);
    const Vec2 o1m2(q2.x - q1.x + std::sin(t) / k, q2.y - q1.y - std::cos(t) / k);
    const double c = o1m1.dot(o1m2) / (o1m1.norm() * o1m2.norm());
    if (std::abs(c) < 1.0) {
      double ph = std::acos(c);
      if (o1m2.x() * std::cos(t) + o1m2.y() * std::sin(t) < 0) ph = -ph;
      return ph / std::abs(k);
    }
  }
  return (q2.x - q1.x) * std::cos(t) + (q2.y - q1.y) * std::sin(t);
}

FlatLocalPath::FlatLocalPath(const FlatConfig& q1, const FlatConfig& q2) : q1_(q1), q2_(q2), v2_(flatV2(q1, q2)) {}

bool FlatLocalPath::degenerate() const {
  const double d = std::hypot(q2_.x - q1_.x, q2_.y - q1_.y);
  return !std::isfinite(v2_) || std::abs(v2_) < std::max(1e-4, 0.05 * d);
}

CurveDerivatives FlatLocalPath::derivatives(double u) const {
  const double v = v2_;
  const CurveDerivatives g1 = canonicalCurve(q1_, u * v);
  const CurveDerivatives g2 = canonicalCurve(q2_, (u - 1.0) * v);
  double a[4];
  alpha(u, a);
  // D^(m) w.r.t. u = v^m (g2 - g1)^(m) w.r.t. s; g1^(m) w.r.t. u = v^m g1^(m) w.r.t. s.
  const Vec2 D0 = g2.p - g1.p, D1 = v * (g2.d1 - g1.d1), D2 = v * v * (g2.d2 - g1.d2),
             D3 = v * v * v * (g2.d3 - g1.d3);
  CurveDerivatives c;
  c.p = g1.p + a[0] * D0;
  c.d1 = v * g1.d1 + a[1] * D0 + a[0] * D1;
  c.d2 = v * v * g1.d2 + a[2] * D0 + 2 * a[1] * D1 + a[0] * D2;
  c.d3 = v * v * v * g1.d3 + a[3] * D0 + 3 * a[2] * D1 + 3 * a[1] * D2 + a[0] * D3;
  return c;
}

FlatPoint FlatLocalPath::at(double u) const {
  const CurveDerivatives c = derivatives(u);
  FlatPoint f;
  f.p = c.p;
  f.dir = direction();
  const double n = c.d1.norm();
  if (n < 1e-12) {  // singular point: keep the end configuration nearest
    const FlatConfig& q = u < 0.5 ? q1_ : q2_;
    f.tau = q.tau;
    f.kappa = q.kappa;
    return f;
  }
  const double n3 = n * n * n;
  const double k_u = cross(c.d1, c.d2) / n3;
  const double dk_du = cross(c.d1, c.d3) / n3 - 3.0 * cross(c.d1, c.d2) * c.d1.dot(c.d2) / (n3 * n * n);
  double tau = std::atan2(c.d1.y(), c.d1.x());
  if (f.dir < 0) tau += kPi;
  f.tau = wrapAngle(tau);
  f.kappa = f.dir * k_u;
  f.dkappa_ds = f.dir * dk_du / n;
  return f;
}

std::vector<FlatPoint> FlatLocalPath::sample(double step_m, double radius_m, double* regularity) const {
  step_m = std::max(step_m, 1e-3);
  // Estimate the body motion with a coarse pass, then sample densely enough.
  auto motion = [&](const FlatPoint& a, const FlatPoint& b) {
    return (b.p - a.p).norm() + radius_m * std::abs(angleDiff(b.tau, a.tau));
  };
  int n = 32;
  std::vector<FlatPoint> pts;
  for (int attempt = 0; attempt < 4; ++attempt) {
    pts.resize(static_cast<std::size_t>(n) + 1);
    double min_speed = 1e300;
    for (int i = 0; i <= n; ++i) {
      const double u = static_cast<double>(i) / n;
      pts[static_cast<std::size_t>(i)] = at(u);
      if (regularity) min_speed = std::min(min_speed, derivatives(u).d1.norm());
    }
    double total = 0.0, worst = 0.0;
    for (int i = 1; i <= n; ++i) {
      const double m = motion(pts[static_cast<std::size_t>(i - 1)], pts[static_cast<std::size_t>(i)]);
      total += m;
      worst = std::max(worst, m);
    }
    if (regularity) {
      const double d = std::hypot(q2_.x - q1_.x, q2_.y - q1_.y);
      *regularity = d > 1e-12 ? min_speed / d : 0.0;
    }
    if (worst <= step_m || n > 20000) break;
    n = std::max(n * 2, static_cast<int>(std::ceil(1.3 * total / step_m)) + 1);
    n = std::min(n, 40000);
  }
  // Exact end configurations (the combination reproduces them to rounding).
  pts.front().p = Vec2(q1_.x, q1_.y);
  pts.front().tau = wrapAngle(q1_.tau);
  pts.front().kappa = q1_.kappa;
  pts.back().p = Vec2(q2_.x, q2_.y);
  pts.back().tau = wrapAngle(q2_.tau);
  pts.back().kappa = q2_.kappa;
  double s = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) s += (pts[i].p - pts[i - 1].p).norm();
    pts[i].s = s;
  }
  return pts;
}

bool FlatLocalPath::admissible(const std::vector<FlatPoint>& pts, double regularity, double kappa_max,
                               double dkappa_ds_max) const {
  if (degenerate() || pts.size() < 2) return false;
  if (regularity < 0.1) return false;  // §6.2: |gamma'| < |p2 - p1| / 10 is rejected
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const FlatPoint& f = pts[i];
    if (!std::isfinite(f.kappa) || std::abs(f.kappa) > kappa_max) return false;
    if (!std::isfinite(f.dkappa_ds) || std::abs(f.dkappa_ds) > dkappa_ds_max) return false;
    if (i > 0 && std::abs(angleDiff(f.tau, pts[i - 1].tau)) > 0.3) return false;  // kink: not regular
  }
  return true;
}

}  // namespace bisnav
