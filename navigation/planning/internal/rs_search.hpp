#pragma once
// Private to bisnav_planning: step 1 of the planner on Reeds-Shepp curves (OMPL
// ReedsSheppStateSpace + RRTConnect, per-plan seeded sampler, iteration budget) and shortcut
// smoothing with RS words; words are later made curvature-continuous by cc_path. No OMPL types.
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "navigation/planning/cc_path.hpp"
#include "navigation/planning/internal/local_planner.hpp"

namespace bisnav::planning_internal {

// Optimal RS word (OMPL's formulae) from a to b with radius rho: segments of curvature
// +-1/rho or 0, travelled lengths in metres, directions.
std::vector<CurvatureSegment> rsWord(const FlatConfig& a, const FlatConfig& b, double rho);

// Exact pose after travelling `t` metres along `word` from `a` (kappa = the segment's curvature).
FlatConfig alongWord(const FlatConfig& a, const std::vector<CurvatureSegment>& word, double t);
double wordLength(const std::vector<CurvatureSegment>& word);

struct RsSearchOptions {
  double rho = 1.0;             // m, RS radius
  double extra_margin = 0.0;    // m, added to the footprint clearance needed along RS words
  long max_iterations = 20000;  // RRTConnect iterations (deterministic budget)
  int shortcut_iterations = 120;
};

// Validity of the RS word from a (footprint at the segment's curvature, every body point moves
// <= step between checks).
bool wordValid(const LocalPlanner& lp, const FlatConfig& a, const std::vector<CurvatureSegment>& word,
               double min_clearance);

// Waypoints start..goal, each consecutive pair joined by a valid RS word; empty on failure.
// `hard_stop` (cancel / overall deadline) ends the search early; `iterations` receives the count.
std::vector<FlatConfig> rsSearch(const LocalPlanner& lp, std::mt19937_64& rng, const Vec2& lo, const Vec2& hi,
                                 const FlatConfig& start, const FlatConfig& goal, const RsSearchOptions& o,
                                 const std::function<bool()>& hard_stop, long* iterations);

// Random shortcuts between points along the waypoint chain (seeded, fixed iteration count).
void rsShortcut(const LocalPlanner& lp, std::mt19937_64& rng, std::vector<FlatConfig>& wps, const RsSearchOptions& o,
                const std::function<bool()>& hard_stop);

}  // namespace bisnav::planning_internal
