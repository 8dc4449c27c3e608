#pragma once
// Continuous-curvature realisation of a Reeds-Shepp-like word in the flat-output space (issue 5,
// technical-notes §6.2 mitigation "curvature-continuous steering method", after the CC-turn idea of
// Fraichard & Scheuer 2004: every curvature step of an RS path is replaced by a clothoid transition).
//
// Input: a start flat configuration q1 (x_H, y_H, tau, kappa1), a goal q2 (with kappa2), and a word of
// piecewise-constant-curvature segments {kappa, length >= 0, dir = +-1} whose concatenation (an RS
// path of radius rho > 1/kappa_max, from OMPL) joins (x1, y1, tau1) to (x2, y2, tau2).
// Construction, on the travelled distance u in [0, U]:
//   1. c(u) = the word's curvature, extended by kappa1 before 0 and kappa2 after U;
//   2. kappa(u) = box average of c over [u - w/2, u + w/2] (piecewise linear, continuous, slope
//      <= max|jump| / w), plus linear end corrections over one w so that kappa(0) = kappa1 and
//      kappa(U) = kappa2 exactly; w = 1.5 (kappa_max + 1/rho) / sigma_max so the slope <= sigma_max;
//   3. heading and position integrated (tau' = dir kappa, H' = dir (cos tau, sin tau));
//   4. the end error (x, y, tau) is driven to < 1e-9 by Gauss-Newton on the segment lengths
//      (weighted minimum-norm steps with the first-order Jacobian of lengthening a segment);
//   5. the result is rejected if |kappa| > kappa_max or |dkappa/du| > sigma_max anywhere.
// The curvature is continuous everywhere, also at cusps (dir changes; v = 0 there, the steering
// stays put), so max_curvature_jump is 0. The last sample is set to q2 exactly (residual < 1e-9).
// Pure functions; thread-safe.
#include <vector>

#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/planning/steering.hpp"

namespace bisnav {

struct CurvatureSegment {
  double kappa = 0.0;   // 1/m, w.r.t. the forward body direction
  double length = 0.0;  // m travelled (>= 0)
  int dir = 1;          // +1 forward, -1 reverse
};

struct CcOptions {
  double kappa_max = 1.0;   // 1/m
  double sigma_max = 1.0;   // 1/m^2, bound on |dkappa/ds|
  double word_kappa = 1.0;  // 1/m, |kappa| of the word's arcs (1/rho)
  double step = 0.01;       // m, integration / sample spacing along u
  int max_iterations = 25;
};

// Samples (s = travelled distance, dir, dkappa_ds = dkappa/du) from q1 to q2; empty on failure
// (no convergence, bounds violated). `word` is merged (same kappa and dir) internally.
std::vector<FlatPoint> ccRealise(const FlatConfig& q1, const FlatConfig& q2, std::vector<CurvatureSegment> word,
                                 const CcOptions& options);

// Merges consecutive segments with the same curvature and direction; drops zero-length ones.
std::vector<CurvatureSegment> mergeWord(const std::vector<CurvatureSegment>& word);

}  // namespace bisnav
