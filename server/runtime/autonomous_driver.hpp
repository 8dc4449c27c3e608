#pragma once
// The "autonomous" scenario driver (issue 6 item 6): the MissionRunner drives the simulated car
// from its start to a goal on a map built by SLAM — the same pipeline the server runs.
//
// Phases: [mapping] -> planning -> executing -> done.
//   Map source (exactly one):
//     map: <file>               a saved map (map_store.hpp, .bnmap; relative to the scenario file);
//                               the scenario start is the start pose in the map frame.
//     map_from: <scenario>      a mapping scenario (driver type mapping) run once with its own seed,
//                               its map cached in the temp directory under a name that hashes the
//                               scenario, world and vehicle files and the executable's path, size
//                               and mtime (so an edited world or a rebuilt binary re-maps).
//     mapping: {...}            a mapping phase IN THIS RUN: the block is a mapping driver block
//                               (mapping_driver.hpp); the route is driven while mapping, the map is
//                               saved (temp file) and reloaded, and the autonomous phase starts where
//                               the route ended, at the mapping SLAM's pose estimate.
//   Planning: Planner (navigation/planning/planner.hpp) on the distance field of the map's obstacle
//     grid, from the localised start state (the car is stopped) to the goal. The first plan is
//     made while the car waits (synchronous, simulated time does not advance). Replans (the
//     runner's ReplanMonitor) plan from the request's state on the map grid PLUS the cells hit by
//     the recent scans (obstacles that appeared since the map was made) and are handed back after
//     planner.replan_latency_s of simulated time; a failed replan clears the request so that the
//     monitor can fire again after its cooldown. Replan policy (session 4): the recent-scan cells
//     within the car's footprint grown by safety_margin + 0.4 m are not obstacles (the car's own
//     place); a start closer to a mapped obstacle than safety_margin is planned with no margin; a
//     replan reversing more than max_reverse_m is tried again forward-only and REJECTED when there is
//     no forward plan (the only laser looks forward). Each replan is in the metrics' replan_log.
//   Executing: MissionRunner every tick. Localisation "slam" (SlamLocaliser: GPF/EKF in
//     localisation mode; its correction runs before the tick, outside the tick timing) or
//     "odometry" (dead reckoning, for comparison). Goal reached = MissionRunner::arrived():
//     position and heading within goal_tolerance at the end of the plan.
//
// YAML (driver block):
//   driver:
//     type: autonomous
//     map: file.bnmap | map_from: exec_map_lanes.yaml | mapping: {route_from: ..., speed: ...}
//     goal: {x: 70, y: 26.5, theta_deg: 180}
//     goal_tolerance: {position: 0.3, heading_deg: 10}
//     speed: 1.5                    # m/s, planner v_max (<= vehicle v_max)
//     localiser: slam               # slam | odometry
//     filter: gpf                   # gpf | ekf (slam localiser)
//     prediction: true              # moving-obstacle TTC prediction in the avoidance
//     avoidance: true
//     planner: {budget_s: 5, safety_margin: 0.15, attempts: 3, replan_latency_s: 0.5, max_reverse_m: 10}
//     selector: {flat_position_m: 1.0, flat_heading_deg: 15}
// Metrics (addMetrics): reached, time_s, path_length_m, replans, replans_failed,
//   mode_fraction {flat, ttb, frozen}, mode_switches, tracking {lateral_rms_m, lateral_max_m,
//   heading_rms_deg} (true pose vs the reference at tau, flat-mode ticks only), max_abs_accel,
//   max_abs_jerk, accel {speedup_max, brake_max, jerk_speedup_max, jerk_brake_max, limits...},
//   after_slowdown {...}, tick_us {p50, p99, max}, localiser_us {...}, localisation errors,
//   plan {...}, goal_error {...}. Wall-time figures (tick_us, *_us, plan.time_ms) are the only
//   non-deterministic ones and are never written into the tick log.
#include "server/runtime/scenario_driver.hpp"

namespace bisnav {

// Registers the "autonomous" driver type (the CLI calls it next to registerMappingDriver; the
// mapping driver type must be registered too for map_from / mapping).
void registerAutonomousDriver();

}  // namespace bisnav
