#pragma once
// Small planning worlds shared by the replan tests (replan_planner_test, crowd_detour_test).
#include <cmath>
#include <cstdint>

#include "navigation/core/grid.hpp"
#include "navigation/mapping/distance_field.hpp"
#include "navigation/planning/planner.hpp"

namespace bisnav::test {

// A w x h m grid of `res` m cells, origin at (0, 0), every cell `fill`.
inline OccupancyGrid grid(double w, double h, double res, std::uint8_t fill) {
  OccupancyGrid g;
  g.geometry.width = static_cast<int>(std::lround(w / res));
  g.geometry.height = static_cast<int>(std::lround(h / res));
  g.geometry.resolution = res;
  g.cells.assign(g.geometry.cells(), fill);
  return g;
}

// Every cell whose centre lies in [x0, x1] x [y0, y1] set to v.
inline void setBox(OccupancyGrid& g, double x0, double y0, double x1, double y1, std::uint8_t v) {
  for (int r = 0; r < g.geometry.height; ++r)
    for (int c = 0; c < g.geometry.width; ++c) {
      const Vec2 p = g.geometry.cellCentre(c, r);
      if (p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1) g.cells[g.geometry.index(c, r)] = v;
    }
}

// A stored grid, its distance field and a request on it.
struct PlanningWorld {
  OccupancyGrid stored;
  DistanceField field;
  PlanRequest req;
};

// A room (x < 12) and a 2 m wide dead-end lane (x 12..40) the car stands in, facing the end: the goal
// in the room can only be reached by reversing about 20 m down the lane.
inline PlanningWorld deadEndLane() {
  PlanningWorld lane;
  lane.stored = grid(44.0, 16.0, 0.1, OccupancyGrid::kOccupied);
  setBox(lane.stored, 0.5, 0.5, 12.0, 15.5, OccupancyGrid::kFree);
  setBox(lane.stored, 12.0, 7.0, 40.0, 9.0, OccupancyGrid::kFree);
  lane.field = buildDistanceField(lane.stored);
  lane.req.start = VehicleState{30.05, 8.0, 0.0, 0.0, 0.0};
  lane.req.goal = Pose2{5.0, 8.0, M_PI};
  return lane;
}

// The replan tests' planner options: the scenarios' footprint margin, a generous budget.
inline PlannerOptions replanTestOptions(double budget_s = 10.0) {
  PlannerOptions o;
  o.budget_s = budget_s;
  o.safety_margin_m = 0.15;
  return o;
}

}  // namespace bisnav::test
