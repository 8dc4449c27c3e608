#pragma once
// Private: necessary condition for a path (no OMPL). H must travel through cells whose obstacle
// distance is at least the radius of the disc the footprint contains around H.
#include "navigation/core/grid.hpp"

namespace bisnav::planning_internal {

// True if a and b lie in the same 8-connected component of {cells with dist >= r}.
bool sameFreeComponent(const DistanceField& field, const Vec2& a, const Vec2& b, double r);

}  // namespace bisnav::planning_internal
