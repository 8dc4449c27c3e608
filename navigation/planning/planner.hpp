#pragma once
// bisnav motion planner: the paper's two-step scheme in the flat-output space (paper §2.3-2.5,
// technical-notes §6).
//
//   1. Holonomic path of the flat output H in (x_H, y_H, tau) with OMPL RRTConnect and straight
//      local paths, footprint-checked against the DistanceField (§6.1 step 1).
//   2. Approximation by recursive subdivision with the flat steering method (§6.1 step 2).
//   3. Shortcut smoothing with the steering method (§6.1 step 3).
//   4. Speed profile (time parameterisation, §6.3): forward-backward pass on the arc length with
//      v <= v_max, |a| <= a_max, lateral acceleration, |phi_dot| <= phi_rate_max, v = 0 at cusps,
//      then a C3 time law (quintic-smoothstep blends) so that y''' exists and |jerk| is bounded.
//
// Steering method: the canonical-curve combination of §6.2 (Lamiraux's "flic", re-implemented after
// verify/flic.py). Chosen because it works directly on the flat configuration (x, y, tau, kappa), is
// C-infinity inside a local path and matches (tau, kappa) exactly at both ends, so the planned path
// is curvature-continuous everywhere (max_curvature_jump = 0, unlike Reeds-Shepp). §6.2 warns that
// its topological property does NOT hold for generic neighbours (lateral / rotational offsets), so
// the subdivision of an arbitrary holonomic path may stall. Mitigations implemented (§6.2 list):
//   * the holonomic path's tau is re-aligned with the direction of motion before approximation;
//   * subdivision has a minimum segment length; where it stalls, the failing section is repaired by
//     a bidirectional search (RRTConnect) in the flat configuration space whose local planner is the
//     steering method itself, forward and reverse, which inserts cusp manoeuvres where needed;
//   * if the repair fails too, the same flat-space search runs on the whole query.
// CC-Steer (Fraichard & Scheuer) was not implemented (time); the limitation is documented in
// docs/planner.md.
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
  int smoothing_iterations = 150;
  double min_subdivision_m = 0.10;  // subdivision stops (stalls) below this H distance
  bool allow_reverse = true;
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
  std::string stage;              // "two-step", "two-step+repair", "flat-rrt": which stage produced the path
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
