#pragma once
// The headless scenario runner (issue 3): world + vehicle + pedestrians from a scenario file, a
// ScenarioDriver (scenario_driver.hpp) in the loop, simulated time as fast as possible (or paced to
// real time), deterministic for a given seed, one JSON metrics object at the end and optionally a
// JSON-lines log (one line per control tick, one per laser scan).
//
// Metrics (always present): scenario, vehicle (its name), sim_time_s, wall_time_s, realtime_factor, ticks, scans, distance_m,
// collisions {static, static_at_fault, pedestrian, pedestrian_at_fault, pedestrian_while_moving,
// pedestrian_at_fault_fresh, pedestrian_at_fault_within_stopping, pedestrian_at_fault_unseen (diagnoses: collision.hpp)}, min_clearance_m {pedestrian, static}
// (null when nothing was in range), seed, end_reason ("driver_finished" | "time_limit" |
// "collision"), odometry_drift_m, cpu_time_s, realtime_factor_cpu (sim time / process CPU time);
// then the driver's own metrics (addMetrics). wall_time_s, realtime_factor, cpu_time_s and
// realtime_factor_cpu are the only non-deterministic values and are never written to the log.
//
// Thread-safety: a run uses the calling thread only; independent runs may execute in parallel.
#include <cstdint>
#include <iosfwd>
#include <string>

#include <nlohmann/json.hpp>

#include "navigation/core/result.hpp"
#include "server/runtime/scenario_config.hpp"
#include "server/runtime/scenario_driver.hpp"

namespace bisnav {

struct RunOptions {
  std::uint64_t seed = 1;
  bool seed_given = false;      // false: use the scenario's `seed`
  bool realtime = false;        // pace simulated time to the wall clock
  std::ostream* log = nullptr;  // JSON lines, or nullptr
};

// Runs a loaded scenario to its end. Errors: the driver factory's (unknown type, bad block).
Result<nlohmann::json> runScenario(const ScenarioConfig& scenario, const RunOptions& options);

// loadScenarioFile + runScenario.
Result<nlohmann::json> runScenarioFile(const std::string& path, const RunOptions& options);

}  // namespace bisnav
