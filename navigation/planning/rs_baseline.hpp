#pragma once
// Benchmark baseline (issue 5): OMPL ReedsSheppStateSpace + RRTConnect + PathSimplifier, with the
// SAME footprint checker, map, curvature bound (kappa_margin * kappaMax) and budget as Planner.
// The RS state is the flat output H with heading tau (kappa = 0 for the footprint). Its motion
// validator spaces checks along the RS curve (not the chord, the OMPL 1.5.2 trap), with the same
// rule as the flat planner (every body point moves <= check_step_m between checks).
// No speed profile: the result's trajectory is left empty; the metrics (length, cusps, curvature,
// curvature jump at the RS segment joins, clearance) are filled. OMPL's process-wide RNG is used.
#include "navigation/planning/planner.hpp"

namespace bisnav {

PlanResult planReedsSheppBaseline(const std::shared_ptr<const VehicleModel>& model,
                                  const std::shared_ptr<const DistanceField>& field, const PlannerOptions& options,
                                  const PlanRequest& request);

}  // namespace bisnav
