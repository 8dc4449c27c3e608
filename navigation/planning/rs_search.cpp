// Reeds-Shepp words and their footprint check (see internal/rs_search.hpp). OMPL stays in this file.
#include "navigation/planning/internal/rs_search.hpp"

#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "navigation/core/angle.hpp"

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

std::vector<CurvatureSegment> dubinsWord(const FlatConfig& a, const FlatConfig& b, double rho) {
  // The six Dubins words in normalised form (A. Walker's formulation of Shkel & Lumelsky 2001), written
  // out rather than taken from OMPL: OMPL 1.5's DubinsStateSpace asserts on its own rounding for
  // distances of tens of turning radii (dubinsLSR: "fabs(p * sin(alpha + t) ...) < 2 * DUBINS_EPS"
  // aborted a plan from lane 1 to lane 2 of the car park). Each candidate is integrated and kept only
  // when it ends at b, so a numerically poor candidate is dropped, never returned.
  const double two_pi = 2.0 * kPi;
  auto mod2pi = [&](double x) { return x - two_pi * std::floor(x / two_pi); };
  const double dx = (b.x - a.x) / rho, dy = (b.y - a.y) / rho, d = std::hypot(dx, dy);
  const double th = d > 1e-12 ? std::atan2(dy, dx) : a.tau;  // coincident: the heading's frame (0 gave a 2 pi loop)
  const double al = mod2pi(a.tau - th), be = mod2pi(b.tau - th);
  const double sa = std::sin(al), sb = std::sin(be), ca = std::cos(al), cb = std::cos(be), cab = std::cos(al - be);
  const double kl = 1.0 / rho, kr = -1.0 / rho;
  struct Cand { double k[3]; double l[3]; bool ok; };
  Cand cands[6];
  int nc = 0;
  {  // LSL
    const double psq = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sa - sb);
    const double t1 = std::atan2(cb - ca, d + sa - sb);
    cands[nc++] = Cand{{kl, 0.0, kl}, {mod2pi(t1 - al), std::sqrt(std::max(psq, 0.0)), mod2pi(be - t1)}, psq >= 0.0};
  }
  {  // RSR
    const double psq = 2.0 + d * d - 2.0 * cab + 2.0 * d * (sb - sa);
    const double t1 = std::atan2(ca - cb, d - sa + sb);
    cands[nc++] = Cand{{kr, 0.0, kr}, {mod2pi(al - t1), std::sqrt(std::max(psq, 0.0)), mod2pi(t1 - be)}, psq >= 0.0};
  }
  {  // LSR
    const double psq = -2.0 + d * d + 2.0 * cab + 2.0 * d * (sa + sb);
    const double p = std::sqrt(std::max(psq, 0.0));
    const double t0 = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, p);
    cands[nc++] = Cand{{kl, 0.0, kr}, {mod2pi(t0 - al), p, mod2pi(t0 - be)}, psq >= 0.0};
  }
  {  // RSL
    const double psq = -2.0 + d * d + 2.0 * cab - 2.0 * d * (sa + sb);
    const double p = std::sqrt(std::max(psq, 0.0));
    const double t0 = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, p);
    cands[nc++] = Cand{{kr, 0.0, kl}, {mod2pi(al - t0), p, mod2pi(be - t0)}, psq >= 0.0};
  }
  {  // RLR
    const double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sa - sb)) / 8.0;
    const double ph = std::atan2(ca - cb, d - sa + sb);
    const double p = mod2pi(two_pi - std::acos(std::clamp(c, -1.0, 1.0)));
    const double t = mod2pi(al - ph + mod2pi(0.5 * p));
    cands[nc++] = Cand{{kr, kl, kr}, {t, p, mod2pi(al - be - t + mod2pi(p))}, std::abs(c) <= 1.0};
  }
  {  // LRL
    const double c = (6.0 - d * d + 2.0 * cab + 2.0 * d * (sb - sa)) / 8.0;
    const double ph = std::atan2(ca - cb, d + sa - sb);
    const double p = mod2pi(two_pi - std::acos(std::clamp(c, -1.0, 1.0)));
    const double t = mod2pi(-al - ph + 0.5 * p);
    cands[nc++] = Cand{{kl, kr, kl}, {t, p, mod2pi(be - al - t + mod2pi(p))}, std::abs(c) <= 1.0};
  }
  std::vector<CurvatureSegment> best;
  double best_len = std::numeric_limits<double>::infinity();
  const double tol = 1e-6 * std::max(1.0, rho * d);
  for (int i = 0; i < nc; ++i) {
    const Cand& c = cands[i];
    if (!c.ok) continue;
    std::vector<CurvatureSegment> w;
    double len = 0.0;
    for (int k = 0; k < 3; ++k)
      if (c.l[k] * rho > 1e-12) {
        w.push_back({c.k[k], c.l[k] * rho, 1});
        len += c.l[k] * rho;
      }
    if (!(len < best_len)) continue;
    const FlatConfig e = alongWord(a, w, len + 1.0);
    if (std::hypot(e.x - b.x, e.y - b.y) > tol || std::abs(angleDiff(e.tau, b.tau)) > 1e-6) continue;
    best = std::move(w);
    best_len = len;
  }
  return best;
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
