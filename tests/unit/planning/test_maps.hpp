#pragma once
// Synthetic maps for the planner tests (free grid with axis-aligned box obstacles).
#include <memory>

#include "navigation/core/grid.hpp"
#include "navigation/mapping/distance_field.hpp"

namespace bisnav::test {

inline OccupancyGrid freeGrid(double w_m, double h_m, double res = 0.05, Vec2 origin = Vec2::Zero()) {
  OccupancyGrid g;
  g.geometry.width = static_cast<int>(std::lround(w_m / res));
  g.geometry.height = static_cast<int>(std::lround(h_m / res));
  g.geometry.resolution = res;
  g.geometry.origin = origin;
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kFree);
  return g;
}

inline void box(OccupancyGrid& g, double x0, double y0, double x1, double y1) {
  for (int r = 0; r < g.geometry.height; ++r)
    for (int c = 0; c < g.geometry.width; ++c) {
      const Vec2 p = g.geometry.cellCentre(c, r);
      if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) g.cells[g.geometry.index(c, r)] = OccupancyGrid::kOccupied;
    }
}

inline std::shared_ptr<const DistanceField> field(const OccupancyGrid& g) {
  return std::make_shared<const DistanceField>(buildDistanceField(g));
}

}  // namespace bisnav::test
