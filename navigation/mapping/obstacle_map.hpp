#pragma once
// Obstacle map built during the mapping drive (paper §2.2; issue 4 §3). An OctoMap occupancy tree
// (one layer, z = 0) behind this wrapper: every laser beam is inserted at the SLAM pose — free
// along the ray, occupied at the hit; a beam with no return frees the ray up to
// `no_return_free_m`. The tree is unbounded, so the map extends in any direction as the car drives
// (±1600 m at 5 cm). Moving pedestrians do not stay: occupancy is clamped at `clamp_max`, so once
// the pedestrian has walked away the beams that now pass through the cell clear it after
// ceil(logit(clamp_max) / -logit(prob_miss)) scans (6 with the defaults).
//
// OctoMap types never appear here (pimpl). Frames: map frame; units m. Not thread-safe (one owner:
// the mapping loop); export functions return independent values.
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "navigation/core/grid.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct ObstacleMapOptions {
  double resolution = 0.05;     // m, leaf size
  double prob_hit = 0.7;        // sensor model
  double prob_miss = 0.4;
  double clamp_min = 0.12;      // occupancy clamping thresholds
  double clamp_max = 0.9;
  double occupied_threshold = 0.5;
  double max_range = 30.0;      // m, hits beyond only free the ray up to here
  double no_return_free_m = 0.0;  // m, free space along beams with no return (0 = none)
};

struct ScanInsertStats {
  std::size_t beams = 0, hits = 0, no_return = 0, skipped = 0;  // skipped = NaN/inf ranges
};

class ObstacleMap {
 public:
  explicit ObstacleMap(ObstacleMapOptions options = {});
  ~ObstacleMap();
  ObstacleMap(ObstacleMap&&) noexcept;
  ObstacleMap& operator=(ObstacleMap&&) noexcept;
  ObstacleMap(const ObstacleMap&) = delete;
  ObstacleMap& operator=(const ObstacleMap&) = delete;

  const ObstacleMapOptions& options() const { return opt_; }
  // Inserts one scan taken at map_from_vehicle (laser pose from scan.vehicle_from_laser).
  ScanInsertStats insertScan(const LaserScan& scan, const Pose2& map_from_vehicle);
  // One ray from `from` to `to`, occupied at `to` when `hit`.
  void insertRay(const Vec2& from, const Vec2& to, bool hit);
  void clear();

  // Occupancy probability at p, nullopt when unknown.
  std::optional<double> occupancy(const Vec2& p) const;
  bool isOccupied(const Vec2& p) const;

  // Known cells as a grid at the tree resolution. geometry == nullptr: the bounding box of the
  // known cells (origin on the cell lattice). Occupied where p > occupied_threshold.
  OccupancyGrid toGrid(const GridGeometry* geometry = nullptr) const;

  // Brings the inner nodes up to date and prunes uniform regions. insertScan() does it every 25
  // scans and the whole-tree queries below before they read; logically const (the represented
  // map does not change).
  void compact() const;

  std::size_t leafCount() const;    // known leaves (a pruned leaf counts once)
  std::size_t memoryBytes() const;  // OctoMap's memoryUsage()
  bool empty() const;

 private:
  struct Impl;
  void insertRayLayer(const Vec2& from, const Vec2& to, bool hit, int layer);
  ObstacleMapOptions opt_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bisnav
