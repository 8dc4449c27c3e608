#pragma once
// Flat steering method: the canonical-curve combination of technical-notes §6.2 (Lamiraux's "flic",
// laas/hpp-kwsplus flicDirectPath; re-implemented after verify/flic.py). Works on flat configurations
// q = (x_H, y_H, tau, kappa) of the flat output H. One local path has ONE motion direction (sign of
// v2); cusps only occur at the junction of two local paths, where (tau, kappa) is continuous.
//
//   gamma(u) = (1 - a(u)) g1(u v2) + a(u) g2((u - 1) v2),  a(u) = 10u^3 - 15u^4 + 6u^5,  u in [0, 1]
//   g_i = canonical circle through q_i (tangent tau_i, curvature kappa_i), by arc length.
//
// Endpoints are exact (gamma(0) = q1, gamma(1) = q2 including tau and kappa), the curve is C-inf
// inside. See planner.hpp for the caution on its topological property and the mitigations.
// Pure functions; thread-safe.
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {

// One point of a sampled flat path.
struct FlatPoint {
  Vec2 p = Vec2::Zero();  // H, map frame
  double tau = 0.0;       // forward-frame heading
  double kappa = 0.0;     // curvature w.r.t. the forward body direction
  double dkappa_ds = 0.0; // d kappa / d (travelled arc length)
  double s = 0.0;         // travelled arc length from the start of the sampled path
  int dir = 1;            // +1 forward, -1 reverse
  FlatConfig config() const { return {p.x(), p.y(), tau, kappa}; }
};

// Derivatives of gamma with respect to u.
struct CurveDerivatives {
  Vec2 p, d1, d2, d3;
};

class FlatLocalPath {
 public:
  FlatLocalPath() = default;
  FlatLocalPath(const FlatConfig& q1, const FlatConfig& q2);

  const FlatConfig& from() const { return q1_; }
  const FlatConfig& to() const { return q2_; }
  double v2() const { return v2_; }
  int direction() const { return v2_ < 0.0 ? -1 : 1; }
  bool degenerate() const;  // |v2| too small: no usable curve

  CurveDerivatives derivatives(double u) const;
  FlatPoint at(double u) const;  // configuration at u (s left 0)

  // Samples with u uniform, dense enough that every body point within `radius_m` of H moves at most
  // `step_m` between consecutive samples. s is the cumulative chord length.
  // `regularity` (optional) receives min_u |gamma'(u)| / |p2 - p1|.
  std::vector<FlatPoint> sample(double step_m, double radius_m, double* regularity = nullptr) const;

  // Admissibility of the sampled curve (§6.1 step 2, §6.2 rejection rules): not degenerate,
  // |kappa| <= kappa_max, |dkappa/ds| <= dkappa_ds_max, regular (|gamma'| >= |p2 - p1| / 10).
  bool admissible(const std::vector<FlatPoint>& pts, double regularity, double kappa_max,
                  double dkappa_ds_max) const;

 private:
  FlatConfig q1_, q2_;
  double v2_ = 0.0;
};

// v2 of §6.2 (computeFlatV2): signed length parameter, < 0 = backward motion.
double flatV2(const FlatConfig& q1, const FlatConfig& q2);

// Canonical curve of q at arc length s: value and derivatives up to order 3 w.r.t. s.
CurveDerivatives canonicalCurve(const FlatConfig& q, double s);

}  // namespace bisnav
