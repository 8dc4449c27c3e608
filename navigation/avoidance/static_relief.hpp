#pragma once
// Sector distances with the static map taken into account (design addition to paper §3 / tech-notes §3).
//
// The §3 sub-models react to every return the same way; with the verified thresholds a car-park lane
// (parked cars 1.3-3 m from the laser in the diagonal sectors) already slows a 1.5 m/s car to ~0.4 V_d
// and pushes its steering by ~0.15 rad, so the flat law leaves its validity domain on a route the
// planner has already cleared of those obstacles (with its safety margin). Here a return whose end
// point lies within match_radius_m of an obstacle of the static map (the distance field the plan was
// made on; unknown cells and points outside the grid count as obstacles there too) counts relief_m
// farther than measured. Unmapped returns (pedestrians, a van parked after the
// mapping run) enter unchanged, and a mapped obstacle still acts when it comes really close (after a
// large deviation or a localisation error): a mapped return at r acts like an unexpected one at
// r + relief_m (linearly less between guard_m + ramp_m and guard_m, none below guard_m).
//
// Same sector geometry as computeSectorDistances (navigation/perception/sectors.hpp).
// map_from_vehicle: the estimated pose of R when the scan was taken (map frame). Pure, no allocation.
#include "navigation/core/grid.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/perception/sectors.hpp"

namespace bisnav {

struct StaticReliefOptions {
  double match_radius_m = 0.25;  // m, end point this close to a mapped obstacle = "mapped"
  // m, added to the range of a mapped return beyond guard_m + ramp_m: enough to lift it to 10 m, the
  // "free" reading of the §3 vectors (the sub-models saturate above ~4.5 m: frontal sigma_V sigmoid at
  // 2.95 m, width 0.3 m). With 1.5 m (session 3) parked cars 1.0-1.3 m off the planned path still read
  // 1.7-2.2 m and slowed/steered a car in flat mode (exec_static: 16-46 % of flat time, lateral max
  // 0.19 m, heading rms 2.1 deg over 20 seeds).
  double relief_m = 8.5;
  double guard_m = 0.8;          // m, mapped returns this close count raw
  double ramp_m = 0.7;           // m, the relief grows linearly from guard_m to guard_m + ramp_m
};

struct StaticReliefStats {
  int returns = 0;  // valid returns inside the field
  int mapped = 0;   // of which explained by the static map
};

// Fills `out` like computeSectorDistances, with mapped returns relieved. An empty field relieves nothing.
StaticReliefStats computeRelievedSectorDistances(const LaserScan& scan, const SectorOptions& options,
                                                 const Pose2& map_from_vehicle, const DistanceField& field,
                                                 const StaticReliefOptions& relief, SectorDistances& out);

// Copies `scan` into `out` with the returns the static map explains turned into "no return" (NaN), so
// that the moving-obstacle tracker builds tracks only from what the map does not explain (parked cars
// passed at 1.2 m/s otherwise gave "moving" clusters whose prediction shortened the sectors to ~2 m).
// Reuses out's storage: no allocation once out has held a scan of this size. Returns the mapped count.
int removeMappedReturns(const LaserScan& scan, const Pose2& map_from_vehicle, const DistanceField& field,
                        const StaticReliefOptions& relief, LaserScan& out);

}  // namespace bisnav
