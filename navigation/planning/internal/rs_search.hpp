#pragma once
// Private to bisnav_planning: Reeds-Shepp words (OMPL's formulae; forward-only: Dubins words) for the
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

// Optimal Dubins word (forward only, CSC or CCC; the six closed-form words, each checked to end at b)
// from a to b with radius rho, as segments of the same form (every dir = +1). The steering method and the heuristic of
// a forward-only search (PlannerOptions::allow_reverse = false): the shortest RS word usually has a
// reverse segment there (a goal behind the car or facing it), and the RS length underestimates what
// a forward-only car must drive by the whole turn-around (aggressive seed 1 t = 109 s: the car 8.7 m
// past the goal, a forward plan on the stored map alone NO_PATH after the full expansion budget).
std::vector<CurvatureSegment> dubinsWord(const FlatConfig& a, const FlatConfig& b, double rho);

// Exact pose after travelling `t` metres along `word` from `a` (kappa = the segment's curvature).
FlatConfig alongWord(const FlatConfig& a, const std::vector<CurvatureSegment>& word, double t);
double wordLength(const std::vector<CurvatureSegment>& word);

// Validity of the RS word from a (footprint at the segment's curvature), with the certified
// per-disc sweep `sw` (its margin is the clearance required).
bool wordValid(DiscSweep& sw, const FlatConfig& a, const std::vector<CurvatureSegment>& word);

}  // namespace bisnav::planning_internal
