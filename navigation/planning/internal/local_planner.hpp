#pragma once
// Private to bisnav_planning: the local planner (steering method + footprint check) shared by the
// searches, smoothing and the baseline. No OMPL types.
#include <functional>
#include <random>
#include <vector>

#include "navigation/planning/planner.hpp"
#include "navigation/planning/steering.hpp"

namespace bisnav::planning_internal {

struct LocalSegment {
  FlatLocalPath path;
  std::vector<FlatPoint> pts;  // s from 0 at the segment start
  double length = 0.0;
  double min_clearance = 0.0;
};

class LocalPlanner {
 public:
  LocalPlanner(const VehicleModel& model, const FootprintChecker& checker, const PlannerOptions& o);

  Pose2 poseOf(const FlatConfig& q) const { return model_.fromFlat(q).pose(); }
  // Certified clearance for validity tests: a lower bound from a few bounding circles along the car
  // (dist(centre) - radius, the distance field being 1-Lipschitz) when that bound already clears
  // the margin, else the exact disc-cover clearance. So clearance(q) >= margin <=> the footprint
  // clears the margin, and the value never exceeds the exact clearance.
  double clearance(const FlatConfig& q) const;
  double exactClearance(const FlatConfig& q) const { return checker_.clearance(poseOf(q)); }
  bool valid(const FlatConfig& q) const { return clearance(q) >= margin_; }

  // Steering-method local path from a to b: admissible and collision-free (checked every step_m).
  bool connect(const FlatConfig& a, const FlatConfig& b, LocalSegment* out = nullptr) const;
  // Holonomic straight local path in (x, y, tau) with kappa = 0 (step 1 of the two-step scheme).
  bool straight(const FlatConfig& a, const FlatConfig& b) const;

  double kappaMax() const { return kappa_max_; }
  double dkappaMax() const { return dkappa_max_; }
  double step() const { return step_; }
  double radius() const { return radius_; }
  bool allowReverse() const { return allow_reverse_; }
  double margin() const { return margin_; }
  const VehicleModel& model() const { return model_; }
  const FootprintChecker& checker() const { return checker_; }

 private:
  const VehicleModel& model_;
  const FootprintChecker& checker_;
  double kappa_max_, dkappa_max_, step_, radius_, margin_;
  std::vector<Vec2> circles_;        // bounding circle centres, body frame (R origin)
  std::vector<double> circle_r_;     // their radii
  bool allow_reverse_;
};

}  // namespace bisnav::planning_internal
