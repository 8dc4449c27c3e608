#include "server/runtime/replan_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>

namespace bisnav {

void RecentScans::add(std::shared_ptr<const LaserScan> scan, const Pose2& map_from_vehicle) {
  std::lock_guard lk(mu_);
  ring_[n_ % kCapacity] = ScanAt{std::move(scan), map_from_vehicle};
  ++n_;
}

std::vector<ScanAt> RecentScans::snapshot() const {
  std::vector<ScanAt> out;
  std::lock_guard lk(mu_);
  const std::size_t k = std::min(n_, kCapacity);
  out.reserve(k);
  for (std::size_t i = n_ - k; i < n_; ++i) out.push_back(ring_[i % kCapacity]);
  return out;
}

void RecentScans::clear() {
  std::lock_guard lk(mu_);
  ring_ = {};
  n_ = 0;
}

OccupancyGrid withRecentObstacles(const OccupancyGrid& stored, const std::vector<ScanAt>& scans, const Pose2& car,
                                  const RecentObstacleOptions& o) {
  OccupancyGrid grid = stored;
  const GridGeometry& g = grid.geometry;
  std::vector<std::uint8_t> hits(grid.cells.size(), 0);
  std::vector<std::uint32_t> last_scan(grid.cells.size(), 0);  // 1 + index of the scan that last counted
  for (std::size_t s = 0; s < scans.size(); ++s) {
    if (!scans[s].scan) continue;
    const LaserScan& sc = *scans[s].scan;
    const Pose2 map_from_laser = scans[s].map_from_vehicle * sc.vehicle_from_laser;
    for (std::size_t i = 0; i < sc.size(); ++i) {
      if (!sc.valid(i) || sc.ranges[i] > o.max_range_m) continue;
      const double a = sc.angle(i);
      const Vec2 p = map_from_laser * Vec2(sc.ranges[i] * std::cos(a), sc.ranges[i] * std::sin(a));
      const int c = g.col(p.x()), r = g.row(p.y());
      if (!g.contains(c, r)) continue;
      const std::size_t k = g.index(c, r);
      if (last_scan[k] == s + 1) continue;  // one count per scan and cell
      last_scan[k] = static_cast<std::uint32_t>(s + 1);
      hits[k] = static_cast<std::uint8_t>(std::min(255, hits[k] + 1));
    }
  }
  const double r2 = o.clear_radius_m * o.clear_radius_m;
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const std::size_t k = g.index(c, r);
      if (hits[k] < o.min_hits) continue;
      const Vec2 d = g.cellCentre(c, r) - Vec2(car.x, car.y);
      if (d.squaredNorm() < r2) continue;
      grid.cells[k] = OccupancyGrid::kOccupied;
    }
  }
  return grid;
}

}  // namespace bisnav
