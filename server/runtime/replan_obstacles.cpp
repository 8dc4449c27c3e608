#include "server/runtime/replan_obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <utility>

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

namespace {

// The footprint boxes (grown by `grow`) at the keep-clear poses: true for a point inside any of them.
class KeepClear {
 public:
  KeepClear(const FootprintBox& footprint, const std::vector<Pose2>& poses, double grow) : box_(footprint), grow_(grow) {
    vehicle_from_map_.reserve(poses.size());
    for (const Pose2& p : poses) vehicle_from_map_.push_back(p.inverse());
  }
  bool operator()(const Vec2& centre) const {
    for (const Pose2& v : vehicle_from_map_) {
      const Vec2 q = v * centre;
      if (q.x() >= box_.x_min - grow_ && q.x() <= box_.x_max + grow_ && std::fabs(q.y()) <= box_.half_width + grow_)
        return true;
    }
    return false;
  }

 private:
  FootprintBox box_;
  double grow_;
  std::vector<Pose2> vehicle_from_map_;
};

}  // namespace

void markDiscs(OccupancyGrid& grid, const std::vector<Vec2>& centres, double radius, const FootprintBox& footprint,
               const std::vector<Pose2>& keep_clear, double clear_grow_m) {
  const GridGeometry& g = grid.geometry;
  const KeepClear keptClear(footprint, keep_clear, clear_grow_m + g.resolution);
  const int m = static_cast<int>(std::ceil(radius / g.resolution)) + 1;
  for (const Vec2& p : centres) {
    const int c0 = g.col(p.x()), r0 = g.row(p.y());
    for (int r = r0 - m; r <= r0 + m; ++r) {
      for (int c = c0 - m; c <= c0 + m; ++c) {
        if (!g.contains(c, r)) continue;
        const Vec2 centre = g.cellCentre(c, r);
        if ((centre - p).norm() > radius || keptClear(centre)) continue;
        grid.cells[g.index(c, r)] = OccupancyGrid::kOccupied;
      }
    }
  }
}

int freeFootprint(OccupancyGrid& grid, const FootprintBox& footprint, const Pose2& pose, double grow) {
  const GridGeometry& g = grid.geometry;
  const KeepClear inside(footprint, {pose}, grow);
  const double reach = (std::max({-footprint.x_min, footprint.x_max, footprint.half_width}) + grow) * std::sqrt(2.0) + g.resolution;
  const int m = static_cast<int>(std::ceil(reach / g.resolution));
  const int c0 = g.col(pose.x), r0 = g.row(pose.y);
  int freed = 0;
  for (int r = r0 - m; r <= r0 + m; ++r)
    for (int c = c0 - m; c <= c0 + m; ++c) {
      if (!g.contains(c, r)) continue;
      auto& cell = grid.cells[g.index(c, r)];
      if (cell != OccupancyGrid::kFree && inside(g.cellCentre(c, r))) {  // occupied or unknown
        cell = OccupancyGrid::kFree;
        ++freed;
      }
    }
  return freed;
}

OccupancyGrid withRecentObstacles(const OccupancyGrid& stored, const std::vector<ScanAt>& scans,
                                  const FootprintBox& footprint, const std::vector<Pose2>& keep_clear,
                                  const RecentObstacleOptions& o, const DistanceField* stored_field) {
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
  // The keep-clear boxes: a cell centre inside any of them is never marked (seen or grown).
  const KeepClear keptClear(footprint, keep_clear, o.clear_grow_m + g.resolution);
  std::vector<std::pair<int, int>> live;
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const std::size_t k = g.index(c, r);
      if (hits[k] < o.min_hits) continue;
      const Vec2 centre = g.cellCentre(c, r);
      if (keptClear(centre)) continue;
      grid.cells[k] = OccupancyGrid::kOccupied;
      if (o.live_margin_m > 0.0 && (!stored_field || stored_field->at(centre) > o.explained_m)) live.emplace_back(c, r);
    }
  }
  // Grow the live cells by the margin (a disc of cells), outside the keep-clear boxes.
  const int m = static_cast<int>(std::ceil(o.live_margin_m / g.resolution));
  const double m2 = (o.live_margin_m / g.resolution) * (o.live_margin_m / g.resolution);
  for (const auto& [c0, r0] : live) {
    for (int dr = -m; dr <= m; ++dr) {
      for (int dc = -m; dc <= m; ++dc) {
        if (dc * dc + dr * dr > m2) continue;
        const int c = c0 + dc, r = r0 + dr;
        if (!g.contains(c, r)) continue;
        const std::size_t k = g.index(c, r);
        if (grid.cells[k] == OccupancyGrid::kOccupied) continue;
        if (keptClear(g.cellCentre(c, r))) continue;
        grid.cells[k] = OccupancyGrid::kOccupied;
      }
    }
  }
  return grid;
}

}  // namespace bisnav
