#include "navigation/avoidance/static_relief.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "navigation/core/angle.hpp"

namespace bisnav {
namespace {

// Near a mapped obstacle, or outside the mapped grid (unknown to the planner, so never on a plan).
bool explainedByMap(const DistanceField& field, const Vec2& p, double radius) {
  const int c = field.geometry.col(p.x()), r = field.geometry.row(p.y());
  return !field.geometry.contains(c, r) || field.at(p) <= radius;
}

}  // namespace

StaticReliefStats computeRelievedSectorDistances(const LaserScan& scan, const SectorOptions& o,
                                                 const Pose2& map_from_vehicle, const DistanceField& field,
                                                 const StaticReliefOptions& relief, SectorDistances& out) {
  StaticReliefStats st;
  out.count = std::clamp(o.sectors, 1, SectorDistances::kMaxSectors);
  std::fill(out.d.begin(), out.d.begin() + out.count, o.max_distance);
  const double yaw = scan.vehicle_from_laser.theta;
  const bool have_map = !field.dist.empty();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    double r = scan.ranges[i];
    if (r < o.self_range) continue;
    const int s = SectorDistances::sectorOf(wrapAngle(scan.angle(i) + yaw), o);
    if (s < 0) continue;
    ++st.returns;
    if (have_map) {
      const Vec2 p = map_from_vehicle * scan.pointInVehicle(i);
      if (explainedByMap(field, p, relief.match_radius_m)) {
        ++st.mapped;
        // Ramp: no relief at guard_m and below (a mapped obstacle that close is a danger whatever the
        // plan says), the full relief from guard_m + ramp_m on; continuous and monotonic in r.
        r += relief.relief_m * std::clamp((r - relief.guard_m) / relief.ramp_m, 0.0, 1.0);
      }
    }
    out.d[static_cast<std::size_t>(s)] = std::min(out.d[static_cast<std::size_t>(s)], r);
  }
  return st;
}

int removeMappedReturns(const LaserScan& scan, const Pose2& map_from_vehicle, const DistanceField& field,
                        const StaticReliefOptions& relief, LaserScan& out) {
  out = scan;
  if (field.dist.empty()) return 0;
  int mapped = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const Vec2 p = map_from_vehicle * scan.pointInVehicle(i);
    if (explainedByMap(field, p, relief.match_radius_m)) {
      out.ranges[i] = std::numeric_limits<float>::quiet_NaN();
      ++mapped;
    }
  }
  return mapped;
}

}  // namespace bisnav
