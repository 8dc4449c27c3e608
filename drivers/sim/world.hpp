#pragma once
// The simulated static world: polygons (buildings, walls, kerbs, parked cars) and cylinders
// (poles, trees, reflector beacons), each with a reflectivity in [0, 1] that the laser returns as
// intensity (reflectors ~0.95, everything else <= 0.3). Map frame, metres.
//
// Spatial index: a uniform grid (cell_size, default 2 m) over the bounds of all geometry; every
// polygon edge and every cylinder is listed in each cell its bounding box touches. Rays walk the
// grid with the Amanatides–Woo traversal and stop at the first cell whose exit lies beyond the
// nearest hit, so a ray's cost depends on the cells it crosses, not on the size of the world.
//
// Thread-safety: immutable after create(); every query is const and may run on any thread.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"

namespace bisnav::sim {

enum class ObstacleKind { kBuilding, kWall, kKerb, kCar, kPole, kTree, kReflector, kOther };
const char* obstacleKindName(ObstacleKind k);

struct PolygonObstacle {
  std::vector<Vec2> points;  // closed polygon (last point joins the first), >= 3 points
  ObstacleKind kind = ObstacleKind::kOther;
  double reflectivity = 0.2;
  std::string name;
};

struct CylinderObstacle {
  Vec2 centre = Vec2::Zero();
  double radius = 0.1;
  ObstacleKind kind = ObstacleKind::kPole;
  double reflectivity = 0.2;
  std::string name;
};

struct WorldSpec {
  std::string name = "world";
  std::vector<PolygonObstacle> polygons;
  std::vector<CylinderObstacle> cylinders;  // reflectors are cylinders with kind kReflector
  double cell_size = 2.0;                   // m, spatial index cell
};

struct RayHit {
  double range = 0.0;         // m (max_range when nothing was hit)
  double reflectivity = 0.0;
  bool hit = false;
  bool cylinder = false;      // true: cylinders[index], false: polygons[index]
  int index = -1;
};

// One obstacle within reach of a query, with its distance (0 = overlap).
struct ObstacleContact {
  bool cylinder = false;
  int index = -1;
  double distance = 0.0;
};

class World {
 public:
  // Validates the geometry (names the bad polygon/cylinder) and builds the index.
  static Result<std::shared_ptr<const World>> create(WorldSpec spec);

  const WorldSpec& spec() const { return spec_; }
  Vec2 boundsMin() const { return min_; }
  Vec2 boundsMax() const { return max_; }

  // First static obstacle along o + t d, t in [0, max_range]; d need not be normalised.
  RayHit castRay(const Vec2& o, const Vec2& d, double max_range) const;

  // true when the segment [a, b] crosses a polygon edge or enters a cylinder (pedestrian moves).
  bool segmentBlocked(const Vec2& a, const Vec2& b, double inflate = 0.0) const;

  // Distance from a closed polygon to the nearest static obstacle, searched up to max_dist
  // (returns max_dist when nothing is nearer); contacts (distance <= touch) are appended to out.
  double polygonClearance(const std::vector<Vec2>& poly, double max_dist, std::vector<ObstacleContact>* out = nullptr,
                          double touch = 0.0) const;

  // Nearest point of any static obstacle boundary to p within radius (false when none).
  bool nearestObstaclePoint(const Vec2& p, double radius, Vec2* nearest) const;
  // The nearest boundary point of each obstacle (polygon or cylinder) within radius of p (cleared first).
  void nearbyObstaclePoints(const Vec2& p, double radius, std::vector<Vec2>* out) const;

  bool insideObstacle(const Vec2& p) const;

  std::size_t segmentCount() const { return segs_.size(); }

 private:
  struct Seg {
    Vec2 a, b;
    int poly;
  };
  explicit World(WorldSpec spec);
  void build();
  int cellIndex(int cx, int cy) const { return cy * nx_ + cx; }
  void cellRange(const Vec2& lo, const Vec2& hi, int* cx0, int* cy0, int* cx1, int* cy1) const;
  // Distinct item ids (segments >= 0, cylinders encoded as -1 - i) in the cells of a box.
  void gather(const Vec2& lo, const Vec2& hi, std::vector<int>* ids) const;

  WorldSpec spec_;
  std::vector<Seg> segs_;
  Vec2 min_ = Vec2::Zero(), max_ = Vec2::Zero();
  double cell_ = 2.0;
  int nx_ = 1, ny_ = 1;
  std::vector<std::uint32_t> cell_start_;  // CSR: items of cell k are items_[cell_start_[k] .. cell_start_[k+1])
  std::vector<int> items_;
  // Polygons whose bounding box overlaps each cell (point-in-obstacle queries), same CSR layout.
  std::vector<std::uint32_t> poly_cell_start_;
  std::vector<int> poly_items_;
};

}  // namespace bisnav::sim
