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
  std::array<int, SectorDistances::kMaxSectors> beams{}, blinded{};
  const double near = std::max(o.self_range, static_cast<double>(scan.range_min));
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const double r = scan.ranges[i];
    const int s = SectorDistances::sectorOf(wrapAngle(scan.angle(i) + yaw), o);
    if (s < 0) continue;
    const auto k = static_cast<std::size_t>(s);
    ++beams[k];
    if (std::isfinite(r) && r >= 0.0 && r <= near) {
      ++blinded[k];
      continue;
    }
    if (!scan.valid(i) || r < o.self_range) continue;
    out.d[k] = std::min(out.d[k], r);
  }
  for (int s = 0; s < out.count; ++s) {
    const auto k = static_cast<std::size_t>(s);
    if (beams[k] > 0 && static_cast<double>(blinded[k]) >= o.blind_fraction * static_cast<double>(beams[k])) out.d[k] = 0.0;
  }
}

}  // namespace bisnav
