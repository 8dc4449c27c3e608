#pragma once
// Scenario files (config/scenarios/*.yaml) -> ScenarioConfig. Loading also loads and validates the
// world, the vehicle and every pedestrian trajectory file, so that nothing starts half-configured.
// Relative paths are resolved against the directory of the scenario file.
//
//   scenario:
//     name: carpark_mapping_drive
//     world: ../worlds/carpark.yaml
//     vehicle: ../vehicle/cycab.yaml
//     seed: 1                         # default run seed (bisnav sim run --seed overrides)
//     duration: 900                   # s, simulated time limit
//     control_period: 0.05            # s
//     start: {x: 5, y: 9.5, theta_deg: 0}
//     stop_on_collision: false        # end the run at the first at-fault contact
//     laser:     {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01,
//                 intensity_sigma: 0.02, motion_distortion: false, sweep_time: 0}
//     odometry:  {wheel_speed_sigma: 0.01, scale_left: 1.0, scale_right: 1.0, steer_offset_deg: 0, steer_sigma_deg: 0.1}
//     actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.0}
//     pedestrians:
//       replay:
//         - {format: eth_ucy, file: <path>, seconds_per_frame: 0.04, offset: [x, y], rotation_deg: 0,
//            time_offset: 0, time_scale: 1, radius: 0.25, loop: false}
//         - {format: vci_csv, file: <path>, fps: 29.97, ...}
//       social:
//         - {count: 50, region: [xmin, ymin, xmax, ymax], speed: 1.3, speed_sigma: 0.2,
//            aggressive_fraction: 0.3, radius: 0.25, cross_ahead: 5, tau: 0.5, stuck_s: 3}
//            # stuck_s: patience of a held agent before it gives its goal up (0 = never)
//       scripted:                     # drivers/sim/pedestrians_scripted.hpp
//         - {start: [x, y], waypoints: [[x, y, wait_s], [x, y]], speed: 1.3, radius: 0.25,
//            trigger: {point: [x, y], within: 5, not_before: 0}}   # point defaults to waypoint 0;
//            # no trigger block: walks from t = 0; within: -1 = time only
//     driver: {type: manual, ...}     # see scenario_driver.hpp / manual_driver.hpp
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivers/sim/pedestrians_scripted.hpp"
#include "drivers/sim/simulation.hpp"
#include "drivers/sim/social_force.hpp"
#include "drivers/sim/trajectory_replay.hpp"
#include "drivers/sim/world.hpp"
#include "navigation/core/result.hpp"
#include "navigation/kinematics/vehicle_params.hpp"
#include "server/runtime/yaml_view.hpp"

namespace bisnav {

struct ReplaySourceConfig {
  std::string format;  // "eth_ucy" | "vci_csv"
  std::string file;    // resolved path
  sim::ReplayPlacement placement;
  std::shared_ptr<const sim::TrajectorySet> trajectories;  // loaded
};

struct ScenarioConfig {
  std::string file;           // the scenario file
  std::string dir;            // its directory
  std::string name;
  std::string world_file, vehicle_file;
  sim::WorldSpec world;
  VehicleParams vehicle;
  sim::SimulationConfig sim;  // start, laser, odometry, actuators, seed
  double control_period = 0.05;
  double duration = 600.0;
  bool stop_on_collision = false;
  std::vector<ReplaySourceConfig> replays;
  std::vector<sim::SocialForceConfig> social;
  std::vector<sim::ScriptedPedestrianConfig> scripted;
  std::string driver_type;
  std::optional<YamlView> driver;  // the `driver:` block
};

Result<ScenarioConfig> loadScenarioFile(const std::string& path);
// Adds the scenario's pedestrians to a simulation: replays (ids 10^7 (k+1) + track), social crowds
// (ids 10^5 (k+1) + i, crowd k seeded from (seed, 100 + k)), then the scripted ones (ids 9 * 10^8 + i).
// Used by the scenario runner and by bisnavd's simulated backend, so both see the same pedestrians.
// Error (naming the scenario file) when a scripted pedestrian's leg crosses a static obstacle.
Status addScenarioPedestrians(const ScenarioConfig& scenario, const sim::World& world, std::uint64_t seed,
                              sim::Simulation* simulation);
// Resolve p against dir (absolute paths unchanged).
std::string resolvePath(const std::string& dir, const std::string& p);

}  // namespace bisnav
