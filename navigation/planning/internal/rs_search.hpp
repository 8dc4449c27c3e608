#pragma once
// Private to bisnav_planning: Reeds-Shepp words (OMPL's ReedsSheppStateSpace formulae) for the
// steering method (realised curvature-continuously by cc_path) and the search's heuristic, and the
// footprint check along a word. No OMPL types.
#include <vector>

#include "navigation/planning/cc_path.hpp"
#include "navigation/planning/internal/disc_sweep.hpp"
#include "navigation/planning/internal/local_planner.hpp"

namespace bisnav::planning_internal {

// Optimal RS word (OMPL's formulae) from a to b with radius rho: segments of curvature
// +-1/rho or 0, travelled lengths in metres, directions.
std::vector<CurvatureSegment> rsWord(const FlatConfig& a, const FlatConfig& b, double rho);

// Exact pose after travelling `t` metres along `word` from `a` (kappa = the segment's curvature).
FlatConfig alongWord(const FlatConfig& a, const std::vector<CurvatureSegment>& word, double t);
double wordLength(const std::vector<CurvatureSegment>& word);

// Validity of the RS word from a (footprint at the segment's curvature), with the certified
// per-disc sweep `sw` (its margin is the clearance required).
bool wordValid(DiscSweep& sw, const FlatConfig& a, const std::vector<CurvatureSegment>& word);

}  // namespace bisnav::planning_internal
