// OMPL Reeds-Shepp baseline for `bisnav plan bench` (see rs_baseline.hpp).
#include "navigation/planning/rs_baseline.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>

#include "navigation/planning/internal/local_planner.hpp"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace bisnav {
namespace {

FlatConfig rsConfig(const ob::State* s) {
  const auto* v = s->as<ob::SE2StateSpace::StateType>();
  return {v->getX(), v->getY(), v->getYaw(), 0.0};
}

// Exposes the interpolation along a precomputed RS path (protected in 1.5.2).
class RsSpace : public ob::ReedsSheppStateSpace {
 public:
  using ob::ReedsSheppStateSpace::ReedsSheppStateSpace;
  using ob::ReedsSheppStateSpace::interpolate;
};

class CurveMotionValidator : public ob::MotionValidator {
 public:
  CurveMotionValidator(const ob::SpaceInformationPtr& si, const planning_internal::LocalPlanner& lp, double rho)
      : ob::MotionValidator(si), lp_(lp), rho_(rho) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const auto* space = si_->getStateSpace()->as<RsSpace>();
    const double len = space->distance(a, b);  // m along the curve
    const int n = std::max(1, static_cast<int>(std::ceil(len * (1.0 + lp_.radius() / rho_) / lp_.step())));
    ob::State* s = si_->allocState();
    bool ok = true;
    auto path = space->reedsShepp(a, b);
    for (int i = 1; i <= n && ok; ++i) {
      space->interpolate(a, path, static_cast<double>(i) / n, s);
      ok = lp_.valid(rsConfig(s));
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
  const planning_internal::LocalPlanner& lp_;
  double rho_;
};

}  // namespace

PlanResult planReedsSheppBaseline(const std::shared_ptr<const VehicleModel>& model,
                                  const std::shared_ptr<const DistanceField>& field, const PlannerOptions& options,
                                  const PlanRequest& req) {
  SteadyClock own_clock;
  const Clock& clock = req.clock ? *req.clock : static_cast<const Clock&>(own_clock);
  const double t0 = clock.now();
  const double budget = req.budget_s > 0 ? req.budget_s : options.budget_s;
  PlanResult res;
  res.stage = "ompl-rs";
  auto finish = [&](PlanStatus st, std::string m) {
    res.status = st;
    res.message = std::move(m);
    res.time_ms = (clock.now() - t0) * 1e3;
    return res;
  };
  if (!model || !field || field->geometry.cells() == 0) return finish(PlanStatus::kInvalidStart, "empty map");
  if (!(model->kappaMax() > 1e-6)) return finish(PlanStatus::kNoPath, "vehicle cannot steer");
  FootprintChecker checker(model, field, options.safety_margin_m);
  planning_internal::LocalPlanner lp(*model, checker, options);
  VehicleState s0 = req.start;
  s0.phi = 0.0;
  VehicleState g0{req.goal.x, req.goal.y, req.goal.theta, 0.0, 0.0};
  const FlatConfig qs = model->toFlat(s0), qg = model->toFlat(g0);
  if (!lp.valid(qs)) return finish(PlanStatus::kInvalidStart, "start in collision");
  if (!lp.valid(qg)) return finish(PlanStatus::kInvalidGoal, "goal in collision");

  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  const double rho = 1.0 / lp.kappaMax();
  auto space = std::make_shared<RsSpace>(rho);
  const GridGeometry& g = field->geometry;
  ob::RealVectorBounds b(2);
  b.setLow(0, g.origin.x()); b.setHigh(0, g.origin.x() + g.width * g.resolution);
  b.setLow(1, g.origin.y()); b.setHigh(1, g.origin.y() + g.height * g.resolution);
  space->setBounds(b);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&lp](const ob::State* s) { return lp.valid(rsConfig(s)); });
  si->setMotionValidator(std::make_shared<CurveMotionValidator>(si, lp, rho));
  si->setup();
  ob::ScopedState<ob::SE2StateSpace> s(space), t(space);
  s->setXY(qs.x, qs.y); s->setYaw(qs.tau);
  t->setXY(qg.x, qg.y); t->setYaw(qg.tau);
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  pdef->setStartAndGoalStates(s, t, 1e-9);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const double deadline = t0 + budget;
  ob::PlannerTerminationCondition ptc([&] {
    return (req.cancel && req.cancel->load()) || clock.now() > deadline;
  });
  if (planner->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) {
    if (req.cancel && req.cancel->load()) return finish(PlanStatus::kCancelled, "cancelled");
    return finish(PlanStatus::kTimeout, "no path within the budget");
  }
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  og::PathSimplifier simplifier(si);
  simplifier.simplify(*path, ptc);
  // Metrics along the RS segments.
  double len = 0.0, jump = 0.0, prev_k = std::nan(""), min_c = 1e300;
  int prev_dir = 0, cusps = 0;
  ob::State* tmp = si->allocState();
  for (std::size_t i = 0; i + 1 < path->getStateCount(); ++i) {
    auto rs = space->reedsShepp(path->getState(i), path->getState(i + 1));
    for (int k = 0; k < 5; ++k) {
      const double l = rs.length_[k];
      if (std::abs(l) < 1e-9) continue;
      const double kap = rs.type_[k] == ob::ReedsSheppStateSpace::RS_LEFT ? 1.0 / rho
                         : rs.type_[k] == ob::ReedsSheppStateSpace::RS_RIGHT ? -1.0 / rho : 0.0;
      const int dir = l > 0 ? 1 : -1;
      if (!std::isnan(prev_k)) jump = std::max(jump, std::abs(kap - prev_k));
      if (prev_dir != 0 && dir != prev_dir) ++cusps;
      prev_k = kap;
      prev_dir = dir;
      len += std::abs(l) * rho;
    }
    const double seg = space->distance(path->getState(i), path->getState(i + 1));
    const int n = std::max(1, static_cast<int>(std::ceil(seg / lp.step())));
    for (int j = 0; j <= n; ++j) {
      space->interpolate(path->getState(i), rs, static_cast<double>(j) / n, tmp);
      min_c = std::min(min_c, lp.clearance(rsConfig(tmp)));
    }
  }
  si->freeState(tmp);
  res.length_m = len;
  res.max_abs_curvature = 1.0 / rho;
  res.max_curvature_jump = jump;
  res.cusps = cusps;
  res.min_clearance_m = min_c;
  return finish(PlanStatus::kExact, "path found (ompl-rs)");
}

}  // namespace bisnav
