#pragma once
// One replan (issue 6 §5 "plan again from the current state to the same goal with the current
// obstacle map"), the same code in bisnavd's planner worker (app_planner.cpp) and in the scenario
// runner's autonomous driver, so that each gets the other's fixes:
//  1. the grid: the stored obstacles plus the recent scans (replan_obstacles.hpp), the footprint
//     kept clear at the start and at the goal;
//  2. people margin: cells the stored map does not explain are grown by people_margin_m, then by
//     half of it, then by 0 when the start is inside it or no path keeps it;
//  3. with no people margin left, an invalid start (the avoidance may leave the car closer to an
//     obstacle than the planner's safety margin) is planned again with no safety margin;
//  4. reverse policy: the CyCab's only laser looks forward; a plan that reverses farther than
//     max_reverse_m is planned again forward-only; when there is no forward plan, a search with
//     reverse priced people_reverse_factor per metre (back out a few metres, then forward) is kept
//     when it reverses at most max_reverse_m; else the replan fails with "rejected" (the car holds
//     its place, the monitor asks again after its cooldown), whoever is remembered round the car.
//     With forward_first, forward-only plans are searched first (below).
//     (students001 seed 6: a 54.8 m all-reverse replan through the crowd, 18 rear contacts. Until
//     session 14 the reversing plan was kept when nobody was remembered, for exec_static seed 1, then
//     stuck facing a parked row through 50 rejected replans; exec_static has needed no replan for many
//     sessions (20 seeds, 0 replans), and a 64 m blind reverse kept so met three people in zara01 with
//     the walk-in replay.)
// Thread-safety: a pure function of its arguments (plans on its own grids); may run on any thread.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/planning/planner.hpp"
#include "server/runtime/crowd_detour.hpp"
#include "server/runtime/replan_obstacles.hpp"

namespace bisnav {

struct ReplanPolicy {
  RecentObstacleOptions obstacles;   // live_margin_m is set per attempt from people_margin_m
  double people_margin_m = 1.0;      // first attempt; then half, then 0
  double max_reverse_m = 10.0;       // longer reverse driving: forward-only, a short back-out, or refused
  // The runner's reverse gate holds any reverse motion now (TickTelemetry::out_of_view_near > 0: someone
  // remembered near the car is out of the laser's view, the space behind was not seen free): plans are
  // searched forward-only first (the people-margin sequence, then the stored map alone: the people of the
  // recent scans move, the runner's avoidance / governor / creep handle them), the usual policy only when
  // there is no forward plan even on the stored map (e.g. the car's nose at a parked car).
  // A plan that starts in reverse would stand still under the gate until "blocked" fires again
  // (students001 / aggressive seed 1: 47-61 s of 240 s stood with a reverse command the gate zeroed).
  bool forward_first = false;
  // Expansion budget of forward_first's forward-only search on the stored map alone (at least the
  // planner's PlannerOptions::search_iterations; 0 = just that). A forward way out of a lane is often a
  // 40-80 m loop round a row: with the planner's 20000 the Dubins-guided search found 2 of 11 logged car-park
  // starts (aggressive / students001 replans), with 200000 all 10 that have one, in 0.03-1.1 s. Default 0:
  // with 200000 the car takes those loops through the crowd instead of a short reverse (10 seeds, against
  // 20000: aggressive 2 -> 6 at fault, citr_front 50 -> 30 % reached; docs/execution.md "Session 7: dense").
  // Scenario key planner.forward_search_iterations, bisnavd planner.replan.forward_search_iterations.
  long forward_search_iterations = 0;
  // Crowd detour (crowd_detour.hpp, a kCrowdAhead request): a disc of crowd_radius_m round each of these
  // pedestrians joins the obstacles, the plan is searched with reversing (kept when it reverses at most
  // crowd_max_reverse_m and max_reverse_m and forward_first is false), else forward only, with the people margin once and no
  // fallback, and refused when longer than max_length_m (0 = no bound): the car then keeps its plan.
  // crowd_fallback (any other reason, the crowd of a detour taken before): when there is no plan round
  // the crowd (or only a longer one than max_length_m), the ordinary people-margin sequence follows.
  std::vector<Vec2> crowd;
  double crowd_radius_m = CrowdDetourOptions{}.disc_radius_m;
  double max_length_m = 0.0;
  bool crowd_fallback = false;
  double crowd_max_reverse_m = CrowdDetourOptions{}.max_reverse_m;  // m (capped by max_reverse_m)
  // Reverse priced this much per metre (PlannerOptions::reverse_cost_factor; forward 1) where people are
  // round a car whose laser looks forward only: so that it backs out a few metres and then drives forward
  // rather than reversing the whole way. Used (<= the planner's factor: off)
  //   * by the crowd detour's search (aggressive seed 9: the detour at the start arrived from the west
  //     and reversed its last 9.7 m onto the goal through the goal area's crowd, blind);
  //   * as the reverse policy's last resort: an exact plan reverses farther than max_reverse_m and there
  //     is no forward one (whether or not people are remembered round the car, session 14); the plan
  //     found with this factor is kept when it reverses at most max_reverse_m (aggressive seed 1: 28 of 33 replans rejected, 35-38 m
  //     all-reverse plans, while the car stood 60 s with its nose at a parked car's corner).
  double people_reverse_factor = 8.0;
};

struct ReplanAttempt {
  double people_margin_m = 0.0;
  double safety_margin_m = 0.0;
  bool forward_only = false;
  PlanStatus status = PlanStatus::kNoPath;
  std::string message;
  bool stored_only = false;         // planned on the stored map alone (no recent-scan obstacles; forward_first)
  double reverse_cost_factor = PlannerOptions{}.reverse_cost_factor;  // of the attempt
};

struct ReplanOutcome {
  PlanResult result;               // the plan in force (status kExact) or why there is none
  double people_margin_m = 0.0;    // of the attempt that produced `result`
  double reverse_m = 0.0;          // reverse driving of the first exact plan found (m)
  bool forward_only = false;       // result is the forward-only re-plan
  bool rejected_reverse = false;   // an exact plan existed but reversed too far among remembered people
  bool stored_only = false;        // result is the forward_first plan on the stored map alone
  bool crowd_detour = false;       // planned round policy.crowd
  bool short_reverse = false;      // result is the people_reverse_factor plan (backs out at most max_reverse_m)
  bool freed_start = false;        // the stored map had cells under the car's footprint at the start: freed for the replan
  std::vector<ReplanAttempt> attempts;  // in order
};

// Total length driven in reverse along a trajectory (m).
double reverseLength(const Trajectory& trajectory);

class MissionRunner;
struct ReplanRequest;
// The policy for the replan `request` of `runner` (bisnavd and the scenario driver both build it here):
// the configured people margin, reverse bound and forward search budget; forward_first while the runner's
// reverse gate holds reverse (a static map set, so its tracks are pedestrians, and someone remembered
// near the car out of the laser's view); for a kCrowdAhead request the crowd, the runner's disc radius
// and the length bound (remaining_m + max_extra_m); for another reason with a crowd (a detour's, kept
// for memory_s) the same with crowd_fallback. runner may be null (no gate: forward_first false).
ReplanPolicy replanPolicyFor(const MissionRunner* runner, const ReplanRequest& request, double people_margin_m,
                             double max_reverse_m, long forward_search_iterations);

// `stored`: the map's obstacle grid; `stored_field`: its distance field; `scans`: the recent scans
// with the map pose of R at each; `request`: start (the state when the replan was asked) and goal;
// `options`: the planner's options (safety margin, budget, limits).
ReplanOutcome planReplan(const std::shared_ptr<const VehicleModel>& model, const OccupancyGrid& stored,
                         const DistanceField& stored_field, const std::vector<ScanAt>& scans, const PlanRequest& request,
                         const PlannerOptions& options, const ReplanPolicy& policy, int remembered_tracks);

}  // namespace bisnav
