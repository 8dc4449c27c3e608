#pragma once
// Distance field of an occupancy grid (consumed by the planner's footprint check).
// dist(cell) = Euclidean distance (m) from the cell centre to the nearest occupied-or-unknown cell
// (OpenCV's exact distance transform, DIST_L2 / DIST_MASK_PRECISE), 0 on obstacle cells. Pure and
// thread-safe. Implements the "distance transform" of issue 5 (deliverable 3).
#include "navigation/core/grid.hpp"

namespace bisnav {

// Cells with value kFree are free; every other value (occupied, unknown, intermediate) is an
// obstacle. An empty grid gives an empty field.
DistanceField buildDistanceField(const OccupancyGrid& grid);

}  // namespace bisnav
