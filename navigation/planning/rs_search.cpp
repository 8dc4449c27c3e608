// Step 1 + smoothing on Reeds-Shepp words (see internal/rs_search.hpp). OMPL stays in this file.
#include "navigation/planning/internal/rs_search.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/datastructures/NearestNeighborsSqrtApprox.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <mutex>

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace bisnav::planning_internal {
namespace {

void quiet() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

FlatConfig se2(const ob::State* s) {
  const auto* v = s->as<ob::SE2StateSpace::StateType>();
  return {v->getX(), v->getY(), v->getYaw(), 0.0};
}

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

class Sampler : public ob::StateSampler {
 public:
  Sampler(const ob::StateSpace* space, std::mt19937_64& rng, Vec2 lo, Vec2 hi)
      : ob::StateSampler(space), rng_(rng), lo_(lo), hi_(hi) {}
  void sampleUniform(ob::State* s) override {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto* v = s->as<ob::SE2StateSpace::StateType>();
    v->setX(lo_.x() + u01(rng_) * (hi_.x() - lo_.x()));
    v->setY(lo_.y() + u01(rng_) * (hi_.y() - lo_.y()));
    v->setYaw(-kPi + 2 * kPi * u01(rng_));
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto* v = s->as<ob::SE2StateSpace::StateType>();
    const auto* n = near->as<ob::SE2StateSpace::StateType>();
    v->setX(n->getX() + d * u(rng_));
    v->setY(n->getY() + d * u(rng_));
    v->setYaw(wrapAngle(n->getYaw() + u(rng_)));
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override { sampleUniformNear(s, mean, sd); }

 private:
  std::mt19937_64& rng_;
  Vec2 lo_, hi_;
};

class WordValidator : public ob::MotionValidator {
 public:
  WordValidator(const ob::SpaceInformationPtr& si, const LocalPlanner& lp, double rho, double clear)
      : ob::MotionValidator(si), lp_(lp), rho_(rho), clear_(clear) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const auto* space = si_->getStateSpace()->as<ob::ReedsSheppStateSpace>();
    return wordValid(lp_, se2(a), wordOf(space->reedsShepp(a, b), rho_), clear_);
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last) const override {
    const bool ok = checkMotion(a, b);
    if (!ok) {
      if (last.first) si_->copyState(last.first, a);
      last.second = 0.0;
    }
    return ok;
  }

 private:
  const LocalPlanner& lp_;
  double rho_, clear_;
};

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

bool wordValid(const LocalPlanner& lp, const FlatConfig& a, const std::vector<CurvatureSegment>& word,
               double min_clearance) {
  FlatConfig q = a;
  for (const CurvatureSegment& s : word) {
    const double ds = lp.step() / (1.0 + lp.radius() * std::abs(s.kappa));
    const int n = std::max(1, static_cast<int>(std::ceil(s.length / ds)));
    const std::vector<CurvatureSegment> one{s};
    for (int i = 1; i <= n; ++i) {
      const FlatConfig p = alongWord(q, one, s.length * i / n);
      if (lp.clearance(p) < min_clearance) return false;
    }
    q = alongWord(q, one, s.length);
  }
  return true;
}

std::vector<FlatConfig> rsSearch(const LocalPlanner& lp, std::mt19937_64& rng, const Vec2& lo, const Vec2& hi,
                                 const FlatConfig& start, const FlatConfig& goal, const RsSearchOptions& o,
                                 const std::function<bool()>& hard_stop, long* iterations) {
  quiet();
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(o.rho);
  ob::RealVectorBounds b(2);
  b.setLow(0, lo.x()); b.setHigh(0, hi.x());
  b.setLow(1, lo.y()); b.setHigh(1, hi.y());
  space->setBounds(b);
  space->setStateSamplerAllocator(
      [&rng, lo, hi](const ob::StateSpace* s) { return std::make_shared<Sampler>(s, rng, lo, hi); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  const double clear = lp.margin() + o.extra_margin;
  si->setStateValidityChecker([&lp, clear](const ob::State* s) { return lp.clearance(se2(s)) >= clear; });
  si->setMotionValidator(std::make_shared<WordValidator>(si, lp, o.rho, clear));
  si->setup();
  ob::ScopedState<ob::SE2StateSpace> s(space), g(space);
  s->setXY(start.x, start.y); s->setYaw(start.tau);
  g->setXY(goal.x, goal.y); g->setYaw(goal.tau);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g, 1e-9);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setNearestNeighbors<ompl::NearestNeighborsSqrtApprox>();  // no internal RNG
  planner->setProblemDefinition(pdef);
  planner->setup();
  long count = 0;
  ob::PlannerTerminationCondition ptc([&] { return ++count > o.max_iterations || hard_stop(); });
  const ob::PlannerStatus st = planner->solve(ptc);
  if (iterations) *iterations = count;
  std::vector<FlatConfig> out;
  if (st != ob::PlannerStatus::EXACT_SOLUTION) return out;
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  for (std::size_t i = 0; i < path->getStateCount(); ++i) out.push_back(se2(path->getState(i)));
  if (out.size() < 2) return {};
  out.front() = start;
  out.back() = goal;
  return out;
}

void rsShortcut(const LocalPlanner& lp, std::mt19937_64& rng, std::vector<FlatConfig>& wps, const RsSearchOptions& o,
                const std::function<bool()>& hard_stop) {
  const double clear = lp.margin() + o.extra_margin;
  auto wordBetween = [&](const FlatConfig& a, const FlatConfig& b) {
    FlatConfig a0 = a, b0 = b;
    a0.kappa = 0.0;
    b0.kappa = 0.0;
    return rsWord(a0, b0, o.rho);
  };
  std::vector<std::vector<CurvatureSegment>> words;
  std::vector<double> len;
  auto rebuild = [&] {
    words.clear();
    len.clear();
    for (std::size_t i = 0; i + 1 < wps.size(); ++i) {
      words.push_back(wordBetween(wps[i], wps[i + 1]));
      len.push_back(wordLength(words.back()));
    }
  };
  rebuild();
  // Greedy vertex reduction first (deterministic), then random shortcuts between interior points.
  for (std::size_t i = 0; i + 2 < wps.size() && !hard_stop(); ++i) {
    for (std::size_t j = wps.size() - 1; j > i + 1; --j) {
      const auto w = wordBetween(wps[i], wps[j]);
      double old = 0.0;
      for (std::size_t k = i; k < j; ++k) old += len[k];
      if (wordLength(w) < old && wordValid(lp, wps[i], w, clear)) {
        wps.erase(wps.begin() + static_cast<std::ptrdiff_t>(i) + 1, wps.begin() + static_cast<std::ptrdiff_t>(j));
        rebuild();
        break;
      }
    }
  }
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int it = 0; it < o.shortcut_iterations && wps.size() >= 2 && !hard_stop(); ++it) {
    double total = 0.0;
    for (double l : len) total += l;
    double p1 = u01(rng) * total, p2 = u01(rng) * total;
    if (p1 > p2) std::swap(p1, p2);
    std::size_t i = 0, j = 0;
    double a1 = p1, a2 = p2;
    while (i + 1 < len.size() && a1 > len[i]) { a1 -= len[i]; ++i; }
    while (j + 1 < len.size() && a2 > len[j]) { a2 -= len[j]; ++j; }
    if (i == j) continue;
    FlatConfig qa = alongWord(wps[i], words[i], a1), qb = alongWord(wps[j], words[j], a2);
    qa.kappa = 0.0;
    qb.kappa = 0.0;
    const auto w0 = wordBetween(wps[i], qa), w1 = wordBetween(qa, qb), w2 = wordBetween(qb, wps[j + 1]);
    double old = 0.0;
    for (std::size_t k = i; k <= j; ++k) old += len[k];
    if (wordLength(w0) + wordLength(w1) + wordLength(w2) >= old - 1e-6) continue;
    if (!wordValid(lp, qa, w1, clear) || !wordValid(lp, wps[i], w0, clear) || !wordValid(lp, qb, w2, clear)) continue;
    std::vector<FlatConfig> nw(wps.begin(), wps.begin() + static_cast<std::ptrdiff_t>(i) + 1);
    nw.push_back(qa);
    nw.push_back(qb);
    nw.insert(nw.end(), wps.begin() + static_cast<std::ptrdiff_t>(j) + 1, wps.end());
    wps = std::move(nw);
    rebuild();
  }
}

}  // namespace bisnav::planning_internal
