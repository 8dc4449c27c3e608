// Reeds-Shepp words and their footprint check (see internal/rs_search.hpp). OMPL stays in this file.
#include "navigation/planning/internal/rs_search.hpp"

#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <cmath>

namespace ob = ompl::base;

namespace bisnav::planning_internal {
namespace {

std::vector<CurvatureSegment> wordOf(const ob::ReedsSheppStateSpace::ReedsSheppPath& p, double rho) {
  std::vector<CurvatureSegment> w;
  for (int k = 0; k < 5; ++k) {
    const double l = p.length_[k];
    if (std::abs(l) < 1e-12 || p.type_[k] == ob::ReedsSheppStateSpace::RS_NOP) continue;
    const double kap = p.type_[k] == ob::ReedsSheppStateSpace::RS_LEFT    ? 1.0 / rho
                       : p.type_[k] == ob::ReedsSheppStateSpace::RS_RIGHT ? -1.0 / rho
                                                                          : 0.0;
    w.push_back({kap, std::abs(l) * rho, l > 0 ? 1 : -1});
  }
  return w;
}

}  // namespace

std::vector<CurvatureSegment> rsWord(const FlatConfig& a, const FlatConfig& b, double rho) {
  // One RS space per thread and radius (constructing an OMPL space per call is costly).
  thread_local std::shared_ptr<ob::ReedsSheppStateSpace> space;
  thread_local double space_rho = -1.0;
  if (!space || space_rho != rho) {
    space = std::make_shared<ob::ReedsSheppStateSpace>(rho);
    space_rho = rho;
  }
  ob::State* s = space->allocState();
  ob::State* t = space->allocState();
  auto* sv = s->as<ob::SE2StateSpace::StateType>();
  auto* tv = t->as<ob::SE2StateSpace::StateType>();
  sv->setXY(a.x, a.y); sv->setYaw(a.tau);
  tv->setXY(b.x, b.y); tv->setYaw(b.tau);
  auto w = wordOf(space->reedsShepp(s, t), rho);
  space->freeState(s);
  space->freeState(t);
  return w;
}

double wordLength(const std::vector<CurvatureSegment>& word) {
  double l = 0.0;
  for (const CurvatureSegment& s : word) l += s.length;
  return l;
}

FlatConfig alongWord(const FlatConfig& a, const std::vector<CurvatureSegment>& word, double t) {
  FlatConfig q = a;
  for (const CurvatureSegment& s : word) {
    const double l = std::min(t, s.length);
    const double d = s.dir, th1 = q.tau + d * s.kappa * l;
    if (std::abs(s.kappa) > 1e-12) {
      q.x += (std::sin(th1) - std::sin(q.tau)) / s.kappa;
      q.y -= (std::cos(th1) - std::cos(q.tau)) / s.kappa;
    } else {
      q.x += d * l * std::cos(q.tau);
      q.y += d * l * std::sin(q.tau);
    }
    q.tau = th1;
    q.kappa = s.kappa;
    t -= l;
    if (t <= 0) break;
  }
  q.tau = wrapAngle(q.tau);
  return q;
}

bool wordValid(DiscSweep& sw, const FlatConfig& a, const std::vector<CurvatureSegment>& word) {
  // Certified per-disc sweep (disc_sweep.hpp) along each segment, at the segment's curvature.
  // Quick reject first: poses every kQuick along the word with an obstacle surely inside the
  // footprint (most words that fail go through an obstacle).
  constexpr double kQuick = 0.25;  // m
  const double total = wordLength(word);
  for (int k = 1, n = static_cast<int>(total / kQuick); k <= n; ++k)
    if (sw.surelyInside(alongWord(a, word, k * kQuick))) return false;
  FlatConfig q = a;
  q.kappa = word.empty() ? a.kappa : word.front().kappa;
  if (!sw.reset(q)) return false;
  // Pieces of <= kPiece: a piece's bookkeeping visits every disc, a pose only those due in it.
  constexpr double kPiece = 0.25;  // m
  for (const CurvatureSegment& s : word) {
    const std::vector<CurvatureSegment> one{s};
    const FlatConfig q0 = q;
    const int n = std::max(1, static_cast<int>(std::ceil(s.length / kPiece)));
    for (int k = 0; k < n; ++k) {
      const double s0 = s.length * k / n, l = s.length / n;
      if (!sw.advance(l, l * std::abs(s.kappa), [&](double f) { return alongWord(q0, one, s0 + l * f); })) return false;
    }
    q = alongWord(q0, one, s.length);
  }
  return sw.settle(q);
}

}  // namespace bisnav::planning_internal
