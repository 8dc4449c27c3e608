#pragma once
// bisnav motion planner: the paper's two-step scheme in the flat-output space (paper §2.3-2.5,
// technical-notes §6), with a curvature-continuous Reeds-Shepp steering method (§6.2 mitigation).
//
//   1. Topology: OMPL ReedsSheppStateSpace (radius rs_radius_factor / kappa_max, > the minimum so
//      the clothoid transitions fit) + RRTConnect, per-plan seeded sampler, footprint checked along
//      each RS word at the segment's curvature (internal/rs_search.hpp). A direct RS word is tried
//      first.
//   2. Smoothing: greedy vertex reduction + random shortcuts between points along the chain, with
//      RS words (iteration count, seeded).
//   3. Approximation by a curvature-continuous path (cc_path.hpp): the RS words are realised with
//      clothoid transitions (box-smoothed curvature, |dkappa/ds| <= sigma_max, cusps only at
//      direction changes with kappa continuous, exact end configurations by Newton on the segment
//      lengths); groups of words grow until the realisation converges and is collision-free
//      (checked every <= check_step_m of body motion).
//   4. Speed profile (speed_profile.hpp, §6.3).
// Why not the §6.2 canonical-curve combination ("flic", steering.hpp, kept with its tests): it has
// no topological property for generic neighbours, so subdivision stalled on tight manoeuvres (the
// previous version solved 4/10 TPCAP cases). Why not a full CC-Steer (Fraichard & Scheuer 2004,
// 48 CC-RS families): not enough time; the realisation here reuses OMPL's RS words instead, and
// has NO proof of the topological property (docs/planner.md lists where it fails).
// Determinism: the stages are budgeted by iteration counts; the time budget and the cancel flag
// are hard stops only (TIMEOUT / CANCELLED). Same seed -> same path.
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
  int smoothing_iterations = 150;  // RS shortcut attempts (count, not time: deterministic)
  double min_subdivision_m = 0.10;  // unused since the CC-RS pipeline (kept for API stability)
  bool allow_reverse = true;
  double rs_radius_factor = 1.1;    // RS topology radius = factor / (kappa_margin * kappaMax)
  long search_iterations = 20000;   // RRTConnect iterations per attempt (deterministic budget)
  int max_attempts = 6;             // searches with fresh draws of the same per-plan RNG
  double cc_step_m = 0.01;          // sample spacing of the curvature-continuous path
  // sigma_max = |dkappa/ds| bound = kappa'(0) * phi_rate_max / this speed (m/s): the speed at which
  // the clothoid transitions are driven with phi_dot = phi_rate_max (the speed profile slows there).
  double sharpness_speed_mps = 0.1;
};

struct PlanRequest {
  VehicleState start;        // R pose and phi (kappa of the start); v ignored (treated as 0)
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
};

}  // namespace bisnav
