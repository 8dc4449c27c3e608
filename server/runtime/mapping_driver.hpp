#pragma once
// The "mapping" scenario driver (issue 4 §6): the scripted operator of the manual driver drives the
// route while SLAM (GPF, and the EKF baseline side by side) and the obstacle map run from the
// simulated laser and odometry only — no ground truth reaches them (truth is used for metrics).
//
// Per tick: the odometry sample feeds the odometry integrator; the increment is predicted into both
// filters at the control rate. On a tick with a new scan: reflectors are extracted, moved from the
// scan stamp to the current vehicle frame with the odometry increment since the stamp, and given to
// update(); the scan is inserted into the obstacle map at the primary filter's pose at the stamp.
// A scan with zero valid beams is skipped and counted (warnings.scans_skipped).
//
// YAML (driver block):
//   driver:
//     type: mapping
//     route_from: carpark_mapping_drive.yaml   # take the manual driver block of that scenario, or
//     manual: {speed: ..., route: [...], ...}  # give it inline (manual_driver.hpp)
//     speed: 1.0                # optional override of the manual speed
//     filter: gpf               # primary filter (obstacle-map pose, saved map): gpf | ekf
//     compare_ekf: true         # run the other filter side by side
//     resolution: 0.05          # m, obstacle map
//     obstacle_range: 12        # m, rays longer than this only free space up to here
//     reflector_radius: 0.05    # m
//     save_map: ""              # map file written at the end (also `bisnav sim run --save-map`)
//     map_name: carpark
// Metrics: localisation {pos_err_max_m, pos_err_rms_m, heading_err_max_deg} (primary filter),
// localisation_<other> (the comparison filter), landmarks {mapped, true, map_rms_m},
// obstacle_map {cells, bytes}, map_saved, warnings.
#include <memory>
#include <string>

#include "server/runtime/scenario_driver.hpp"

namespace bisnav {

// Registers the "mapping" driver type; save_map_override (when non-empty) replaces the block's
// save_map (the CLI's --save-map).
void registerMappingDriver(const std::string& save_map_override = {});

// Strips `--save-map <file>` from a `bisnav sim ...` argument vector (argv[0] = "sim") and
// registers the mapping driver with it. Returns the new argc. Used by server/cli/main.cpp.
int prepareSimMappingArgs(int argc, char** argv);

}  // namespace bisnav
