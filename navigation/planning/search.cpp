// The two OMPL searches of the planner (tech-notes §6.1): the holonomic path (step 1) and the
// flat-space bidirectional search whose local planner is the steering method (stall repair).
// Both use OMPL's RRTConnect with a custom state space, sampler (the per-plan seeded RNG, so a
// plan is deterministic for its seed whatever happened earlier in the process), validity checker
// and motion validator (LocalPlanner). OMPL stays inside this file.
#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/datastructures/NearestNeighborsSqrtApprox.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <mutex>

#include "navigation/planning/internal/local_planner.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace bisnav::planning_internal {
namespace {

void quietOmpl() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

FlatConfig toConfig(const ob::State* s) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return {v->values[0], v->values[1], v->values[2], v->values[3]};
}
void fromConfig(const FlatConfig& q, ob::State* s) {
  auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  v->values[0] = q.x; v->values[1] = q.y; v->values[2] = wrapAngle(q.tau); v->values[3] = q.kappa;
}

// (x_H, y_H, tau, kappa). Holonomic mode: kappa = 0 and straight interpolation; flat mode: the
// steering method is the interpolation.
class PlanSpace : public ob::RealVectorStateSpace {
 public:
  PlanSpace(const SearchContext& ctx, bool flat) : ob::RealVectorStateSpace(4), ctx_(ctx), flat_(flat) {
    const double km = ctx.lp->kappaMax();
    ob::RealVectorBounds b(4);
    b.setLow(0, ctx.lo.x()); b.setHigh(0, ctx.hi.x());
    b.setLow(1, ctx.lo.y()); b.setHigh(1, ctx.hi.y());
    b.setLow(2, -kPi); b.setHigh(2, kPi);
    b.setLow(3, -km); b.setHigh(3, km + 1e-12);
    setBounds(b);
    rho_ = 1.0 / std::max(km, 1e-3);
  }
  double distance(const ob::State* a, const ob::State* b) const override {
    const FlatConfig p = toConfig(a), q = toConfig(b);
    const double dt = rho_ * angleDiff(q.tau, p.tau), dk = 0.5 * rho_ * rho_ * (q.kappa - p.kappa);
    return std::sqrt((q.x - p.x) * (q.x - p.x) + (q.y - p.y) * (q.y - p.y) + dt * dt + dk * dk);
  }
  void interpolate(const ob::State* from, const ob::State* to, double t, ob::State* out) const override {
    const FlatConfig p = toConfig(from), q = toConfig(to);
    if (flat_) {
      FlatLocalPath lp(p, q);
      if (!lp.degenerate()) {
        fromConfig(lp.at(t).config(), out);
        return;
      }
    }
    fromConfig({p.x + t * (q.x - p.x), p.y + t * (q.y - p.y), p.tau + t * angleDiff(q.tau, p.tau),
                flat_ ? p.kappa + t * (q.kappa - p.kappa) : 0.0}, out);
  }
  void enforceBounds(ob::State* s) const override {
    auto* v = s->as<StateType>();
    v->values[2] = wrapAngle(v->values[2]);
    for (int i : {0, 1, 3}) v->values[i] = std::clamp(v->values[i], bounds_.low[i], bounds_.high[i]);
  }
  bool satisfiesBounds(const ob::State* s) const override {
    const auto* v = s->as<StateType>();
    for (int i : {0, 1, 3})
      if (v->values[i] < bounds_.low[i] - 1e-9 || v->values[i] > bounds_.high[i] + 1e-9) return false;
    return std::isfinite(v->values[2]);
  }

 private:
  const SearchContext& ctx_;
  bool flat_;
  double rho_ = 1.0;
};

class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, const SearchContext& ctx, bool flat)
      : ob::StateSampler(space), ctx_(ctx), flat_(flat) {}
  void sampleUniform(ob::State* s) override {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto& rng = *ctx_.rng;
    const double km = 0.9 * ctx_.lp->kappaMax();
    FlatConfig q;
    q.x = ctx_.lo.x() + u01(rng) * (ctx_.hi.x() - ctx_.lo.x());
    q.y = ctx_.lo.y() + u01(rng) * (ctx_.hi.y() - ctx_.lo.y());
    q.tau = -kPi + 2.0 * kPi * u01(rng);
    q.kappa = (flat_ && u01(rng) < 0.5) ? km * (2.0 * u01(rng) - 1.0) : 0.0;
    fromConfig(q, s);
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    FlatConfig q = toConfig(near);
    q.x += d * u(*ctx_.rng); q.y += d * u(*ctx_.rng); q.tau += u(*ctx_.rng);
    fromConfig(q, s);
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override {
    std::normal_distribution<double> n(0.0, sd);
    FlatConfig q = toConfig(mean);
    q.x += n(*ctx_.rng); q.y += n(*ctx_.rng); q.tau += n(*ctx_.rng);
    fromConfig(q, s);
    space_->enforceBounds(s);
  }

 private:
  const SearchContext& ctx_;
  bool flat_;
};

class LocalMotionValidator : public ob::MotionValidator {
 public:
  LocalMotionValidator(const ob::SpaceInformationPtr& si, const SearchContext& ctx, bool flat)
      : ob::MotionValidator(si), ctx_(ctx), flat_(flat) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const FlatConfig p = toConfig(a), q = toConfig(b);
    const bool ok = flat_ ? ctx_.lp->connect(p, q) : ctx_.lp->straight(p, q);
    return ok;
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
  const SearchContext& ctx_;
  bool flat_;
};

std::vector<FlatConfig> runRrtConnect(const SearchContext& ctx, const FlatConfig& start, const FlatConfig& goal,
                                      bool flat) {
  quietOmpl();
  auto space = std::make_shared<PlanSpace>(ctx, flat);
  space->setStateSamplerAllocator(
      [&ctx, flat](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, ctx, flat); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&ctx](const ob::State* s) { return ctx.lp->valid(toConfig(s)); });
  si->setMotionValidator(std::make_shared<LocalMotionValidator>(si, ctx, flat));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> s(space), g(space);
  fromConfig(start, s.get());
  fromConfig(goal, g.get());
  pdef->setStartAndGoalStates(s, g, 1e-9);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setNearestNeighbors<ompl::NearestNeighborsSqrtApprox>();  // no internal RNG: deterministic
  const double extent = (ctx.hi - ctx.lo).norm();
  planner->setRange(flat ? std::clamp(0.15 * extent, 2.0, 6.0) : std::clamp(0.2 * extent, 2.0, 10.0));
  planner->setProblemDefinition(pdef);
  planner->setup();
  ob::PlannerTerminationCondition ptc([&ctx] { return ctx.stop(); });
  const ob::PlannerStatus st = planner->solve(ptc);
  std::vector<FlatConfig> out;
  if (st != ob::PlannerStatus::EXACT_SOLUTION) return out;
  auto path = pdef->getSolutionPath()->as<og::PathGeometric>();
  for (std::size_t i = 0; i < path->getStateCount(); ++i) out.push_back(toConfig(path->getState(i)));
  if (!out.empty()) { out.front() = start; out.back() = goal; }
  return out;
}

// ---- Reeds-Shepp guide (RS-guided two-step) --------------------------------------------------
class GuideSpace : public ob::ReedsSheppStateSpace {
 public:
  using ob::ReedsSheppStateSpace::ReedsSheppStateSpace;
  using ob::ReedsSheppStateSpace::interpolate;
};

FlatConfig se2Config(const ob::State* s) {
  const auto* v = s->as<ob::SE2StateSpace::StateType>();
  return {v->getX(), v->getY(), v->getYaw(), 0.0};
}

class Se2Sampler : public ob::StateSampler {
 public:
  Se2Sampler(const ob::StateSpace* space, const SearchContext& ctx) : ob::StateSampler(space), ctx_(ctx) {}
  void sampleUniform(ob::State* s) override {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto* v = s->as<ob::SE2StateSpace::StateType>();
    v->setX(ctx_.lo.x() + u01(*ctx_.rng) * (ctx_.hi.x() - ctx_.lo.x()));
    v->setY(ctx_.lo.y() + u01(*ctx_.rng) * (ctx_.hi.y() - ctx_.lo.y()));
    v->setYaw(-kPi + 2 * kPi * u01(*ctx_.rng));
  }
  void sampleUniformNear(ob::State* s, const ob::State* near, double d) override {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    auto* v = s->as<ob::SE2StateSpace::StateType>();
    const auto* n = near->as<ob::SE2StateSpace::StateType>();
    v->setX(n->getX() + d * u(*ctx_.rng)); v->setY(n->getY() + d * u(*ctx_.rng)); v->setYaw(wrapAngle(n->getYaw() + u(*ctx_.rng)));
    space_->enforceBounds(s);
  }
  void sampleGaussian(ob::State* s, const ob::State* mean, double sd) override { sampleUniformNear(s, mean, sd); }

 private:
  const SearchContext& ctx_;
};

class GuideMotionValidator : public ob::MotionValidator {
 public:
  GuideMotionValidator(const ob::SpaceInformationPtr& si, const SearchContext& ctx, double rho)
      : ob::MotionValidator(si), ctx_(ctx), rho_(rho) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const auto* space = si_->getStateSpace()->as<GuideSpace>();
    const double len = space->distance(a, b);
    const int n = std::max(1, static_cast<int>(std::ceil(len * (1.0 + ctx_.lp->radius() / rho_) / ctx_.lp->step())));
    ob::State* s = si_->allocState();
    const auto path = space->reedsShepp(a, b);
    bool ok = true;
    for (int i = 1; i <= n && ok; ++i) {
      space->interpolate(a, path, static_cast<double>(i) / n, s);
      ok = ctx_.lp->valid(se2Config(s));
    }
    si_->freeState(s);
    return ok;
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
  const SearchContext& ctx_;
  double rho_;
};

}  // namespace

std::vector<GuidePiece> reedsSheppGuide(const SearchContext& ctx, const FlatConfig& start, const FlatConfig& goal,
                                        double rho) {
  quietOmpl();
  auto space = std::make_shared<GuideSpace>(rho);
  ob::RealVectorBounds b(2);
  b.setLow(0, ctx.lo.x()); b.setHigh(0, ctx.hi.x());
  b.setLow(1, ctx.lo.y()); b.setHigh(1, ctx.hi.y());
  space->setBounds(b);
  space->setStateSamplerAllocator([&ctx](const ob::StateSpace* s) { return std::make_shared<Se2Sampler>(s, ctx); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&ctx](const ob::State* s) { return ctx.lp->valid(se2Config(s)); });
  auto mv = std::make_shared<GuideMotionValidator>(si, ctx, rho);
  si->setMotionValidator(mv);
  si->setup();
  ob::ScopedState<ob::SE2StateSpace> s(space), g(space);
  s->setXY(start.x, start.y); s->setYaw(start.tau);
  g->setXY(goal.x, goal.y); g->setYaw(goal.tau);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, g, 1e-9);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setNearestNeighbors<ompl::NearestNeighborsSqrtApprox>();
  planner->setProblemDefinition(pdef);
  planner->setup();
  ob::PlannerTerminationCondition ptc([&ctx] { return ctx.stop(); });
  std::vector<GuidePiece> out;
  if (planner->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return out;
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  std::vector<ob::State*> st(path->getStates().begin(), path->getStates().end());
  // Shortcuts with the per-plan RNG (OMPL's simplifier would use the process-wide RNG).
  for (int it = 0; it < 60 && st.size() > 2 && !ctx.stop(); ++it) {
    std::uniform_int_distribution<std::size_t> pick(0, st.size() - 1);
    std::size_t i = pick(*ctx.rng), j = pick(*ctx.rng);
    if (i > j) std::swap(i, j);
    if (j < i + 2) continue;
    if (mv->checkMotion(st[i], st[j])) st.erase(st.begin() + static_cast<std::ptrdiff_t>(i) + 1, st.begin() + static_cast<std::ptrdiff_t>(j));
  }
  // Dense samples with curvature and direction; split into same-direction pieces.
  ob::State* tmp = si->allocState();
  GuidePiece cur;
  auto push = [&](const FlatConfig& q, int dir) {
    if (cur.pts.empty()) cur.dir = dir;
    if (dir != cur.dir) {
      FlatConfig last = cur.pts.back();
      last.kappa = 0.0;  // the car stands at a cusp: any kappa is reachable; 0 is the neutral choice
      cur.pts.back() = last;
      out.push_back(std::move(cur));
      cur = GuidePiece{};
      cur.dir = dir;
      cur.pts.push_back(last);
    }
    cur.pts.push_back(q);
  };
  for (std::size_t i = 0; i + 1 < st.size(); ++i) {
    const auto rs = space->reedsShepp(st[i], st[i + 1]);
    const double total = rs.length();
    double acc = 0.0;
    for (int k = 0; k < 5; ++k) {
      const double l = rs.length_[k];
      if (std::abs(l) < 1e-9) continue;
      const double kap = rs.type_[k] == ob::ReedsSheppStateSpace::RS_LEFT ? 1.0 / rho
                         : rs.type_[k] == ob::ReedsSheppStateSpace::RS_RIGHT ? -1.0 / rho : 0.0;
      const int dir = l > 0 ? 1 : -1;
      const int n = std::max(1, static_cast<int>(std::ceil(std::abs(l) * rho / 0.05)));
      for (int j = (out.empty() && cur.pts.empty() && acc == 0.0) ? 0 : 1; j <= n; ++j) {
        const double t = (acc + std::abs(l) * j / n) / total;
        space->interpolate(st[i], rs, std::min(t, 1.0), tmp);
        FlatConfig q = se2Config(tmp);
        q.kappa = kap;
        if (j == 0) { q = start; }
        push(q, dir);
      }
      acc += std::abs(l);
    }
  }
  si->freeState(tmp);
  if (!cur.pts.empty()) out.push_back(std::move(cur));
  if (!out.empty()) out.back().pts.back() = goal;
  for (GuidePiece& p : out) {
    p.cum.assign(p.pts.size(), 0.0);
    for (std::size_t i = 1; i < p.pts.size(); ++i)
      p.cum[i] = p.cum[i - 1] + std::hypot(p.pts[i].x - p.pts[i - 1].x, p.pts[i].y - p.pts[i - 1].y);
  }
  return out;
}

std::vector<FlatConfig> holonomicPath(const SearchContext& ctx, const FlatConfig& start, const FlatConfig& goal) {
  FlatConfig s = start, g = goal;
  s.kappa = 0.0;
  g.kappa = 0.0;
  return runRrtConnect(ctx, s, g, false);
}

std::vector<FlatConfig> flatSearch(const SearchContext& ctx, const FlatConfig& start, const FlatConfig& goal) {
  return runRrtConnect(ctx, start, goal, true);
}

}  // namespace bisnav::planning_internal
