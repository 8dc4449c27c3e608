#pragma once
// The plug-in interface through which the scenario runner (scenario_runner.hpp) asks "what drives
// the car" every control tick. Implementations: "manual" (manual_driver.hpp, an operator following a
// route of waypoints during map building), "mapping" (issue 4: SLAM while the scripted route
// drives), "autonomous" (issue 6: the mission runner). The runner owns the driver.
//
// Per control tick (period ScenarioConfig.control_period_s, default 50 ms) the runner calls, in order:
//   1. observeTruth(truth)   ground truth of this tick, BEFORE tick(). Software drivers use it only
//                            for metrics (e.g. localisation error); a driver that models a human
//                            operator (manual) may steer by it: the operator sees the car park.
//   2. tick(input)           returns the command applied during the next control period.
//   3. addTickLog(line)      may add fields to this tick's JSON log line (keep them small, deterministic).
// The run ends when finished() is true, at the scenario's time limit, or on the stop conditions of
// the scenario. At the end, addMetrics(metrics) adds the driver's own metrics (e.g. "reached": true,
// "loc_error_max_m": 0.12) to the runner's metrics object; `bisnav sim batch` summarises every
// numeric and boolean metric generically, so prefer flat numbers/bools.
//
// Determinism: same seed -> byte-identical log. A driver must derive all randomness from
// DriverContext::seed and never read a clock; its log fields must not contain wall time.
// Thread-safety: called from the runner's single thread only.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "navigation/core/command.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/odometry.hpp"
#include "navigation/core/result.hpp"
#include "navigation/core/vehicle_state.hpp"

namespace bisnav {

class VehicleModel;
class YamlView;
namespace sim {
class World;
}

// What a real car's software has on one control tick. NO ground truth.
struct DriverTickInput {
  double t = 0.0;                        // s, simulated time of this tick
  double dt = 0.05;                      // s, control period (the command is held this long)
  const OdometrySample& odometry;        // this tick's odometry measurement (noisy, biased)
  const OdometryPose& odometry_pose;     // dead-reckoned pose of R from the noisy odometry (odom frame = start pose)
  const LaserScan* scan = nullptr;       // non-null only on ticks where a new scan completed (stamp <= t)
  const LaserScan* rear_scan = nullptr;  // the same for the scenario's second laser (rear_laser), if any
};

// A pedestrian as the simulator knows it (map frame).
struct PedestrianTruth {
  int id = 0;
  double x = 0.0, y = 0.0;    // m
  double vx = 0.0, vy = 0.0;  // m/s
  double radius = 0.25;       // m
};

// Ground truth of one tick, for metrics (and for drivers modelling a human operator).
struct DriverTruth {
  double t = 0.0;
  const VehicleState& state;                         // true state of the car (R pose, phi, v_F)
  const std::vector<PedestrianTruth>& pedestrians;   // active pedestrians only
  const sim::World& world;                           // static geometry (ray cast / clearance queries)
};

class ScenarioDriver {
 public:
  virtual ~ScenarioDriver() = default;
  virtual Command tick(const DriverTickInput& in) = 0;
  // true when the driver has nothing more to do (route driven, mission arrived or aborted).
  virtual bool finished() const = 0;
  virtual void observeTruth(const DriverTruth& /*truth*/) {}
  virtual void addMetrics(nlohmann::json& /*metrics*/) const {}
  virtual void addTickLog(nlohmann::json& /*line*/) const {}
};

// Everything a driver factory receives. References are valid for the driver's whole life.
struct DriverContext {
  const YamlView& config;                      // the scenario's `driver:` block (key `type` already read)
  std::shared_ptr<const VehicleModel> model;   // the simulated car's model (params() has limits, footprint, laser pose)
  const sim::World& world;                     // static world (only for drivers allowed prior knowledge)
  VehicleState initial_state;                  // true start state (map frame); odometry starts at identity
  double control_period_s = 0.05;
  std::uint64_t seed = 0;                      // the run's seed; derive your own streams from it
  std::string scenario_dir;                    // directory of the scenario file, for relative paths
};

using ScenarioDriverPtr = std::unique_ptr<ScenarioDriver>;

// The one factory: maps `driver: {type: manual|mapping|autonomous, ...}` to an instance. Defined in
// scenario_runner.cpp; each driver type has one case there. Errors name the file:line of the block.
// A type that is not built in can also be registered at run time (e.g. by the CLI, which links the
// driver's library) with registerScenarioDriver; a registered type overrides a built-in one.
Result<ScenarioDriverPtr> makeScenarioDriver(const std::string& type, const DriverContext& ctx);

using ScenarioDriverFactory = std::function<Result<ScenarioDriverPtr>(const DriverContext&)>;
void registerScenarioDriver(const std::string& type, ScenarioDriverFactory factory);

}  // namespace bisnav
