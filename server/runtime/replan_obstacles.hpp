#pragma once
// "The current obstacle map" a replan plans on (issue 6 replanning, used by bisnavd and by the
// scenario runner's autonomous driver through replan_planner.hpp): the stored obstacle grid plus
// what the laser sees now. A cell is marked occupied when beam end points of at least `min_hits` of
// the recent scans fall into it (one scan's spurious return does not block a lane), except inside
// the car's footprint (grown by `clear_grow_m` plus one grid cell: the planner's footprint check reads
// the distance field's bilinear neighbours, one cell beyond its boundary discs; grown by clear_grow_m
// alone, anyone within a cell of it made the pose 'in collision' at -0.05 m, session 14) at each
// keep-clear pose: at the start (a pedestrian touching the car must not make the start invalid) and at
// the goal (a pedestrian standing there now must not make the goal invalid; the avoidance deals with
// whoever is still there on arrival). Stored obstacles inside those boxes are kept. (A 1.6 m disc
// around R, the former rule, left the front bumper's neighbourhood blocked - the bumper is 2.1 m ahead
// of R: 'start in collision' in most crowd replans; a box grown by margin + 0.4 m erased the unmapped
// car the car was blocked by 1 m ahead and the replan drove into it again - exec_static seed 4. Hence
// the footprint + 0.1 m, and the cell.)
// Live margin (people): a seen cell that the stored map does not explain (farther than
// `explained_m` from a stored obstacle, by `stored_field`) is a pedestrian or another newcomer; it is
// grown by `live_margin_m`, so the replan keeps the clearance at which the Bayesian avoidance lets the
// car pass (with only the footprint margin the plan would skim standing people and the avoidance
// would hold the car still in front of them: the e2e trap, docs/bisnavd.md "Replanning").
// RecentScans: a fixed ring of the newest scans with the map pose of R at each, written by the
// control thread (pointer copies under a short priority-inheriting mutex, no allocation) and read
// by the planner worker. Thread-safety: RecentScans is safe for one writer and many readers;
// withRecentObstacles is a pure function.
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "navigation/core/grid.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/kinematics/vehicle_params.hpp"
#include "server/runtime/thread_priority.hpp"

namespace bisnav {

struct ScanAt {
  std::shared_ptr<const LaserScan> scan;
  Pose2 map_from_vehicle;  // R in the map frame when the scan was taken (localisation estimate)
};

class RecentScans {
 public:
  static constexpr std::size_t kCapacity = 4;
  void add(std::shared_ptr<const LaserScan> scan, const Pose2& map_from_vehicle);
  std::vector<ScanAt> snapshot() const;  // oldest first
  void clear();

 private:
  mutable PiMutex mu_;
  std::array<ScanAt, kCapacity> ring_{};
  std::size_t n_ = 0;
};

struct RecentObstacleOptions {
  int min_hits = 2;            // scans that must see a cell
  double max_range_m = 15.0;   // beams beyond are ignored (sparse, noisy)
  double clear_grow_m = 0.1;   // growth of the footprint box kept clear at each keep-clear pose (plus one cell)
  double live_margin_m = 0.0;  // growth of the unexplained (live) cells; 0 = none
  double explained_m = 0.25;   // a seen cell this close to a stored obstacle is the stored obstacle
};

// The stored grid with the recently seen obstacles added (see above). `keep_clear`: R poses in the
// map frame (start, goal) whose grown footprint box stays as stored. `stored_field`: the distance
// field of `stored` (needed for live_margin_m > 0; nullptr = every seen cell counts as live).
OccupancyGrid withRecentObstacles(const OccupancyGrid& stored, const std::vector<ScanAt>& scans,
                                  const FootprintBox& footprint, const std::vector<Pose2>& keep_clear,
                                  const RecentObstacleOptions& options = {}, const DistanceField* stored_field = nullptr);

// Marks a disc of `radius` (m) round each of `centres` (map frame) occupied in `grid`, outside the
// keep-clear footprint boxes (as withRecentObstacles; the crowd detour's pedestrians).
void markDiscs(OccupancyGrid& grid, const std::vector<Vec2>& centres, double radius, const FootprintBox& footprint,
               const std::vector<Pose2>& keep_clear, double clear_grow_m);

// Frees the occupied (and unknown) cells of `grid` whose centre lies inside the footprint box at `pose` (R, map
// frame) grown by `grow` (m); returns how many it freed. The car stands there: such cells are a map or
// localisation error.
int freeFootprint(OccupancyGrid& grid, const FootprintBox& footprint, const Pose2& pose, double grow = 0.0);

}  // namespace bisnav
