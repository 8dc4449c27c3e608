#include "navigation/perception/sectors.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

int SectorDistances::sectorOf(double angle, const SectorOptions& o) {
  if (!(angle >= o.fov_min) || !(angle <= o.fov_max)) return -1;
  const int n = std::clamp(o.sectors, 1, kMaxSectors);
  const int i = static_cast<int>(std::floor((angle - o.fov_min) / (o.fov_max - o.fov_min) * n));
  return std::clamp(i, 0, n - 1);
}

void computeSectorDistances(const LaserScan& scan, const SectorOptions& o, SectorDistances& out) {
  out.count = std::clamp(o.sectors, 1, SectorDistances::kMaxSectors);
  std::fill(out.d.begin(), out.d.begin() + out.count, o.max_distance);
  const double yaw = scan.vehicle_from_laser.theta;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.valid(i)) continue;
    const double r = scan.ranges[i];
    if (r < o.self_range) continue;
    const int s = SectorDistances::sectorOf(wrapAngle(scan.angle(i) + yaw), o);
    if (s < 0) continue;
    out.d[static_cast<std::size_t>(s)] = std::min(out.d[static_cast<std::size_t>(s)], r);
  }
}

}  // namespace bisnav
