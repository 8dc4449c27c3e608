#pragma once
// Occupancy-grid files (issue 5):
//  * ROS map_server map: YAML (image, resolution, origin [x, y, yaw], negate, occupied_thresh,
//    free_thresh; yaw must be 0) + PGM/PNG image (row 0 = top). Cells: p = (255 - v) / 255 (or v/255
//    with negate): p > occupied_thresh -> occupied, p < free_thresh -> free, else unknown.
//  * Moving AI .map (SOURCES.md §4a): '.', 'G', 'S' passable, everything else blocked; row 0 = top;
//    the metric cell size is a caller's choice (--cell).
//  * TPCAP parking case CSV (SOURCES.md §4b): one line start(3), goal(3), N, N vertex counts, then
//    vertices; rasterised into a grid around the obstacles, start and goal. Coordinates are
//    RE-CENTRED on the start (cases 13-15 are at ~1e9 m): `offset` maps back to the file's frame.
// Errors name the file and line (and the key / column / value). Not thread-affine; no globals.
#include <string>
#include <vector>

#include "navigation/core/grid.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"

namespace bisnav {

Result<OccupancyGrid> readRosMap(const std::string& yaml_path);
// Writes <yaml_path> and the PGM beside it (same stem, .pgm): free 254, occupied 0, unknown 205.
Status writeRosMap(const OccupancyGrid& grid, const std::string& yaml_path);

Result<OccupancyGrid> readMovingAiMap(const std::string& path, double cell_m);

struct MovingAiProblem {
  int bucket = 0;
  int start_col = 0, start_row = 0, goal_col = 0, goal_row = 0;  // file convention: row 0 = top
  double optimal_length = 0.0;  // cells
};
Result<std::vector<MovingAiProblem>> readMovingAiScen(const std::string& path);
// Centre of a file cell (col, row-from-top) in the map frame of readMovingAiMap.
Vec2 movingAiCellCentre(const OccupancyGrid& grid, int col, int row_from_top);

struct TpcapCase {
  Pose2 start, goal;                          // rear-axle centres, re-centred frame
  Vec2 offset = Vec2::Zero();                 // file frame = re-centred frame + offset
  std::vector<std::vector<Vec2>> obstacles;   // polygons, re-centred frame
  OccupancyGrid grid;
};
Result<TpcapCase> readTpcapCase(const std::string& path, double resolution_m = 0.05, double margin_m = 6.0);

// Dispatch on the extension: .yaml/.yml -> readRosMap, .map -> readMovingAiMap (needs cell_m > 0).
Result<OccupancyGrid> readAnyMap(const std::string& path, double cell_m);

}  // namespace bisnav
