#pragma once
// Private to bisnav_planning: the planner's limits (kappa_max, sharpness) and its certified footprint
// clearance in the flat space, shared by the search, the steering connections and the baseline.
// No OMPL types.
#include <algorithm>
#include <functional>
#include <random>
#include <vector>

#include "navigation/planning/planner.hpp"
#include "navigation/planning/steering.hpp"

namespace bisnav::planning_internal {

// Lipschitz constant of DistanceField::at (bilinear interpolation of a 1-Lipschitz distance): a
// clearance c leaves (c - margin) / kFieldLipschitz of body motion certainly free.
inline constexpr double kFieldLipschitz = 1.4142135623730951;
// Sweeps: a pose passes with clearance >= margin; the next check comes after
// (c - margin) / kFieldLipschitz of body motion (then every pose in between certainly clears the
// margin), but at least kSweepMinStep (2.5 cm, twice finer than the 5 cm sampling of the
// issue) so that a path grazing an obstacle costs a bounded number of checks.
inline constexpr double kSweepMinStep = 0.025;  // m
// Body motion to the next check after a pose of clearance c; negative when the pose collides.
inline double freeMotion(double c, double margin) {
  if (!(c >= margin)) return -1.0;
  return std::max(kSweepMinStep, (c - margin) / kFieldLipschitz);
}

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

  double kappaMax() const { return kappa_max_; }
  double dkappaMax() const { return dkappa_max_; }
  double step() const { return step_; }
  double radius() const { return radius_; }
  // Bound on the motion of any body point per unit of kappa change at fixed H (H moves in the body
  // frame with the steering angle on a bi-steerable car): body motion <= ds (1 + radius |kappa|)
  // + shift_per_kappa |dkappa|.
  double shiftPerKappa() const { return shift_per_kappa_; }
  bool allowReverse() const { return allow_reverse_; }
  double margin() const { return margin_; }
  const VehicleModel& model() const { return model_; }
  const FootprintChecker& checker() const { return checker_; }

 private:
  const VehicleModel& model_;
  const FootprintChecker& checker_;
  double kappa_max_, dkappa_max_, step_, radius_, margin_, shift_per_kappa_ = 0.0;
  std::vector<Vec2> circles_;        // bounding circle centres, body frame (R origin)
  std::vector<double> circle_r_;     // their radii
  bool allow_reverse_;
};

}  // namespace bisnav::planning_internal
