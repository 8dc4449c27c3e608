#pragma once
// Private to bisnav_planning: search in the flat configuration space q = (x_H, y_H, tau, kappa) with
// curvature-continuous motion primitives (issue 5 deliverables 1-3; tech-notes §6.1 two-step scheme).
//
// Step 1 (holonomic): a Dijkstra distance-to-goal over a coarse grid of the cells where the disc the
//   footprint contains around H fits (the paper's "path ignoring the non-holonomic constraints").
//   It gives the search its heuristic and proves unreachability early.
// Step 2 (approximation by feasible sub-paths): a best-first search whose edges are primitives of
//   the flat output: from (x, y, tau, kappa) drive `primitive_m` forward or in reverse while kappa
//   moves linearly towards a target level at a bounded sharpness (a clothoid, then an arc). kappa is
//   a state, so every path the search returns is curvature-continuous with |dkappa/ds| <= sigma_max,
//   also at cusps (v = 0 there, the steering does not jump). Nodes are pruned on a (x, y, tau, kappa,
//   dir) lattice but keep their exact continuous state (hybrid search). Every edge is footprint
//   checked with the certified per-disc sweep of disc_sweep.hpp (each disc re-checked when its own
//   free motion (v - margin) / sqrt2 runs out, at least every kSweepMinStep of its motion).
//   Lazy: a successor's sweep and the Reeds-Shepp part of its heuristic are computed when it is
//   taken from the open list (the goal tree's likewise); most generated nodes never are.
//   The goal is reached exactly by the caller's steering method (`connect`, the curvature-continuous
//   Reeds-Shepp realisation of cc_path.hpp), tried from expanded nodes ("analytic expansion").
// Why a lattice of clothoid primitives rather than subdividing one RS/holonomic path: the
//   subdivision needs a steering method with the topological property near arbitrary pairs; the
//   CC-RS realisation does not have it near obstacles (docs/planner.md), while every primitive here
//   is feasible by construction and the steering method is only needed near the goal.
// Determinism: expansions are budgeted by count; the seed perturbs edge costs ("search again").
// No OMPL type here (OMPL's RS distance is used inside the .cpp for the heuristic).
#include <cstdint>
#include <functional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "navigation/core/grid.hpp"
#include "navigation/planning/internal/local_planner.hpp"

namespace bisnav::planning_internal {

struct CcSearchOptions {
  double sigma_max = 1.0;        // 1/m^2, fastest sharpness (phi_dot_max at the transition speed)
  double sigma_smooth = 0.1;     // 1/m^2, sharpness drivable at cruise speed (preferred)
  double kappa_max = 1.0;        // 1/m
  double primitive_m = 0.6;      // m travelled by one primitive
  double xy_cell_m = 0.3;        // lattice cell for pruning
  int heading_bins = 72;
  int kappa_levels = 5;          // odd: -kmax .. 0 .. +kmax
  double reverse_factor = 1.3;   // cost per metre in reverse
  double cusp_penalty_m = 2.0;   // cost of one direction change
  double sharp_penalty = 3.0;    // m, cost of one transition at sigma_max (the car slows down for it)
  double heuristic_weight = 1.5;
  double rs_radius = 1.0;        // m, radius of the RS heuristic (1 / kappa_max)
  double connect_range_m = 12.0; // m, goal connections tried from nodes within this heuristic distance
  long max_expansions = 60000;
  int goal_tree_nodes = 150;     // primitives driven away from the goal: extra connection targets
  int goal_tree_tries = 3;       // tree targets tried per goal connection (besides the goal)
  double cost_noise = 0.0;       // relative per-cell cost perturbation (seed != 1: "search again")
  bool allow_reverse = true;
};

// The steering method used for the exact goal connection: a checked, curvature-continuous path from
// a to b (s from 0), or empty; also empty when it would cost max_cost or more (legCost; +inf: any).
using ConnectFn = std::function<std::vector<FlatPoint>(const FlatConfig& a, const FlatConfig& b, double max_cost)>;

struct CcSearchResult {
  std::vector<FlatConfig> waypoints;       // node configurations start .. last node, then the goal
  std::vector<std::vector<FlatPoint>> legs;  // leg i joins waypoints[i] to waypoints[i+1] (s from 0)
  long expansions = 0;
  bool unreachable = false;                // step 1 proved no holonomic path for the disc around H
};

// Radius of the disc the footprint contains around H (minus 1.5 cells): H must travel through
// cells where this disc fits.
double discRadiusAroundH(const VehicleModel& model, double resolution);

// Coarse passability for step 1 (independent of start and goal; built once per map): a coarse
// cell is free when the disc fits at some fine cell inside it.
struct CoarseFree {
  GridGeometry g;
  std::vector<std::uint8_t> free;
  static CoarseFree build(const DistanceField& field, double disc_radius, double cell_m);
};

// Holonomic distance-to-goal of H (step 1, Dijkstra, 8-connected); +inf where unreachable.
// The Dijkstra runs lazily: at(p) resumes it until p's cell is settled, so a plan pays for the part
// of the map its search looks at (values are exact either way). Not thread-safe (mutable state).
class HolonomicHeuristic {
 public:
  HolonomicHeuristic(const CoarseFree& cf, const Vec2& goal_h);
  double at(const Vec2& p) const;
  bool reachable(const Vec2& p) const { return at(p) < 1e299; }

 private:
  void settle(int i) const;
  GridGeometry g_;
  std::vector<std::uint8_t> free_;
  mutable std::vector<float> d_;
  mutable std::priority_queue<std::pair<float, int>, std::vector<std::pair<float, int>>, std::greater<>> open_;
  mutable float frontier_ = -1.0f;  // last distance taken from the queue
};

// Samples a primitive from q: direction dir, kappa towards `kappa_target` at `sigma`, `length` m,
// integrated in steps <= max_step, output every <= out_step (s from 0, first point = q).
std::vector<FlatPoint> samplePrimitive(const FlatConfig& q, int dir, double kappa_target, double sigma,
                                       double length, double max_step, double out_step);

CcSearchResult ccSearch(const LocalPlanner& lp, const DistanceField& field, const HolonomicHeuristic& hol,
                        const FlatConfig& start, const FlatConfig& goal, const CcSearchOptions& o,
                        std::mt19937_64& rng, const ConnectFn& connect, const std::function<bool()>& hard_stop);

// Smoothing: replaces runs of legs by one steering-method connection when it costs less (same cost
// terms as the search: length, reverse, cusps, fast transitions). At most `attempts` connections.
void shortcutLegs(CcSearchResult& r, const ConnectFn& connect, const CcSearchOptions& o, int attempts,
                  const std::function<bool()>& hard_stop);

// Concatenates legs into one path: s continuous, tau unwrapped across legs, the joint sample
// dropped when the direction does not change and kept twice (one per direction) at a cusp.
std::vector<FlatPoint> joinLegs(const std::vector<std::vector<FlatPoint>>& legs);

// Cost of a sampled path with the search's cost terms.
double legCost(const std::vector<FlatPoint>& leg, const CcSearchOptions& o);

}  // namespace bisnav::planning_internal
