#pragma once
// Obstacle map -> pixmap for display and the planner (paper §2.2: "the obstacle map is turned into
// a pixmap"), and the grown map (obstacles dilated by the car, distance transform kept for
// clearance queries). OpenCV stays in the .cpp. Pure functions, thread-safe.
#include <cstdint>
#include <vector>

#include "navigation/core/grid.hpp"

namespace bisnav {

// 8-bit grey image, row 0 = TOP (image convention), ROS map_server values: occupied 0,
// free 254, unknown 205.
struct Pixmap {
  int width = 0, height = 0;
  double resolution = 0.05;     // m per pixel
  Vec2 origin = Vec2::Zero();   // map position of the bottom-left corner
  std::vector<std::uint8_t> pixels;  // width * height, row-major from the top
  std::uint8_t at(int col, int row_from_top) const { return pixels[static_cast<std::size_t>(row_from_top) * width + col]; }
};

// Resample to another resolution: a coarse cell is occupied if any fine cell is, else free when at
// least half of its fine cells are free, else unknown. resolution <= 0 keeps the grid's.
OccupancyGrid resampleGrid(const OccupancyGrid& grid, double resolution);
Pixmap toPixmap(const OccupancyGrid& grid, double resolution = 0.0);

struct GrownMap {
  OccupancyGrid grown;      // occupied where the clearance is below the car's radius; unknown kept
  DistanceField clearance;  // distance to the nearest occupied/unknown cell of the ORIGINAL grid
  double radius_m = 0.0;
};
// radius_m: the car's dilation radius (e.g. the circumscribed radius of the footprint about the
// reference point used by the planner).
GrownMap growMap(const OccupancyGrid& grid, double radius_m);

}  // namespace bisnav
