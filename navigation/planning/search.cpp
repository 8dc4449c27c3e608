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

}  // namespace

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
