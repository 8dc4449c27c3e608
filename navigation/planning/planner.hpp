#pragma once
// bisnav motion planner: the paper's two-step scheme in the flat-output space (paper §2.3-2.5,
// technical-notes §6), curvature-continuous by construction.
//
//   0. Validation: NaN, outside the map, start/goal in collision (with the clearance), 0x0 map,
//      phi_max = 0, and no free corridor for the disc the footprint contains around H (NO_PATH in ms).
//   1. Holonomic step: Dijkstra distance-to-goal of H over a coarse grid of the cells where that
//      disc fits (the path "ignoring the non-holonomic constraints"; internal/cc_search.hpp).
//   2. Approximation by feasible sub-paths: a best-first search in q = (x_H, y_H, tau, kappa) whose
//      edges are clothoid-then-arc primitives of the flat output (|kappa| <= kappa_max, |dkappa/ds|
//      <= sigma_max, kappa continuous also at cusps), guided by max(holonomic distance, Reeds-Shepp
//      distance) and pruned on an (x, y, heading) lattice (hybrid A*). The goal is reached exactly by
//      the steering method (below) from search nodes to the goal or to a small tree of primitives
//      driven out of the goal (for goals in slots).
//   3. Steering method: the curvature-continuous realisation of the Reeds-Shepp word (OMPL's RS
//      formulae; cc_path.hpp: box-smoothed curvature = clothoid transitions, Newton on the segment
//      lengths, endpoints exact), with the §6.2 canonical curves (steering.hpp) for near-straight
//      words; every result is footprint-checked.
//   4. Smoothing: shortcuts with the steering method between waypoints of the chain (paper §2.4),
//      kept when cheaper (length, reverse, cusps, fast transitions).
//   5. Speed profile (speed_profile.hpp, §6.3).
// Why a primitive search rather than subdividing one holonomic path with the steering method
// (§6.1 as written): the subdivision terminates only with a steering method that has the
// topological property; neither the §6.2 curves (degenerate for lateral offsets) nor the CC-RS
// realisation (no proof, deviates near obstacles) has it, and both stalled in tight places (3/10
// TPCAP cases). Here every edge is feasible by construction; the steering method is needed only
// for the last metres, where the goal tree gives it room. The holonomic path still comes first and
// guides the search (paper step 1).
// Determinism: the search is budgeted by expansions; the time budget and the cancel flag are hard
// stops only (TIMEOUT / CANCELLED). Same seed -> same path; another seed perturbs the edge costs.
//
// Frames and units: map frame, metres, radians, seconds. Poses are of R (rear-axle mid-point).
// Thread-safety: a Planner is immutable after construction; plan() is const, re-entrant and may run
// on several threads at once (each call uses its own OMPL objects and its own seeded RNG).
// Pure: no files, no threads; time comes from the injected Clock.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "navigation/core/clock.hpp"
#include "navigation/core/grid.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/core/trajectory.hpp"
#include "navigation/core/vehicle_state.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {
namespace planning_internal {
struct CoarseFree;
}

enum class PlanStatus { kExact, kInvalidStart, kInvalidGoal, kNoPath, kTimeout, kCancelled };

// "EXACT", "INVALID_START", "INVALID_GOAL", "NO_PATH", "TIMEOUT", "CANCELLED".
std::string_view planStatusName(PlanStatus s);

struct PlannerOptions {
  double budget_s = 1.0;        // default time budget when PlanRequest::budget_s <= 0
  double check_step_m = 0.05;   // footprint check spacing along the path (<= 0.05 m)
  double safety_margin_m = 0.0; // extra clearance required around the footprint
  double dt = 0.05;             // s, trajectory sample period (control period)
  // Kinematic limits for the speed profile; <= 0 means "take VehicleParams::limits".
  double v_max = 0.0;           // m/s forward (speed of H)
  double v_reverse_max = 0.0;   // m/s reverse
  double a_max = 0.0;           // m/s^2
  double j_max = 0.0;           // m/s^3
  double a_lat_max = 0.0;       // m/s^2
  double phi_rate_max = 0.0;    // rad/s
  double kappa_margin = 0.98;   // local paths must keep |kappa| <= kappa_margin * kappaMax()
  int smoothing_iterations = 60;   // shortcut connections tried (count, not time: deterministic)
  bool allow_reverse = true;
  // Search cost per metre driven in reverse (>= 1; forward costs 1). A replan among people with a front
  // laser only raises it so that the car backs out no farther than it must (replan_planner.hpp).
  double reverse_cost_factor = 1.3;
  double rs_radius_factor = 1.1;    // steering-method RS radius = factor / (kappa_margin * kappaMax)
  long search_iterations = 20000;   // search expansions (deterministic budget)
  double cc_step_m = 0.01;          // sample spacing of the curvature-continuous path
  // sigma_max = |dkappa/ds| bound = kappa'(0) * phi_rate_max / this speed (m/s): the speed at which
  // the clothoid transitions are driven with phi_dot = phi_rate_max (the speed profile slows there).
  double sharpness_speed_mps = 0.1;
};

struct PlanRequest {
  VehicleState start;        // R pose and phi (kappa of the start); v = v_F: the speed profile starts at it
                             // when the first leg goes that way (a replan while driving), else at rest
  Pose2 goal;                // R pose; goal steering phi = 0
  std::uint64_t seed = 1;    // "search again" = another seed
  double budget_s = 0.0;     // <= 0: PlannerOptions::budget_s
  const std::atomic<bool>* cancel = nullptr;  // polled during the search
  const Clock* clock = nullptr;               // nullptr: a SteadyClock owned by the call
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  std::string message;            // one line: why (clearance of a bad start, the failed stage, ...)
  Trajectory trajectory;          // empty unless kExact
  double time_ms = 0.0;
  double length_m = 0.0;          // H path length
  double min_clearance_m = 0.0;   // min distance footprint-discs to obstacles along the path (start clearance if invalid)
  double max_abs_curvature = 0.0; // 1/m, of H
  double max_curvature_jump = 0.0;// 1/m, max |kappa| jump between consecutive path samples beyond the smooth change
  int cusps = 0;
  std::string stage;              // "cc-rs-direct", "cc-rs", "cc-rs(retry N)": which stage produced the path
};

// The footprint covered by small discs on its boundary (spacing <= 0.1 m) plus points on its axis,
// checked against the DistanceField (see footprint_checker.cpp).
class FootprintChecker {
 public:
  FootprintChecker(std::shared_ptr<const VehicleModel> model, std::shared_ptr<const DistanceField> field,
                   double safety_margin_m = 0.0);
  // Signed clearance (m) of the footprint at the R pose: min over discs of dist(centre) - radius.
  // Negative = collision. Outside the map the distance is 0, so the pose is invalid.
  double clearance(const Pose2& map_from_vehicle) const;
  bool valid(const Pose2& p) const { return clearance(p) >= margin_; }
  const std::vector<Vec2>& discCentres() const { return centres_; }  // body frame (R origin)
  double discRadius() const { return radius_; }
  const VehicleModel& model() const { return *model_; }
  const DistanceField& field() const { return *field_; }

 private:
  std::shared_ptr<const VehicleModel> model_;
  std::shared_ptr<const DistanceField> field_;
  std::vector<Vec2> centres_;
  double radius_ = 0.0;
  double margin_ = 0.0;
};

class Planner {
 public:
  Planner(std::shared_ptr<const VehicleModel> model, std::shared_ptr<const DistanceField> field,
          PlannerOptions options = {});
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  PlanResult plan(const PlanRequest& request) const;

  const PlannerOptions& options() const { return options_; }
  const FootprintChecker& checker() const { return checker_; }

 private:
  std::shared_ptr<const VehicleModel> model_;
  std::shared_ptr<const DistanceField> field_;
  PlannerOptions options_;
  FootprintChecker checker_;
  std::shared_ptr<const planning_internal::CoarseFree> coarse_;  // step 1's passability, per map
};

}  // namespace bisnav
