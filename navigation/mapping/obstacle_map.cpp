// OctoMap-backed obstacle map (see obstacle_map.hpp).
#include "navigation/mapping/obstacle_map.hpp"

#include <algorithm>
#include <cmath>

#include <octomap/OcTree.h>

namespace bisnav {

// The map is one z layer [0, res) of the octree, written twice: at z = res/2 and at z = 3 res/2.
// Both keys (0x8000, 0x8001) share every ancestor, so each inner node has all 8 children once the
// area is known and OctoMap's pruning can merge uniform (clamped) free space; with a single layer
// only 4 of 8 children ever exist and nothing prunes (115 MB for the car park instead of < 50).
struct ObstacleMap::Impl {
  explicit Impl(const ObstacleMapOptions& o) : tree(o.resolution) {
    tree.setProbHit(o.prob_hit);
    tree.setProbMiss(o.prob_miss);
    tree.setClampingThresMin(o.clamp_min);
    tree.setClampingThresMax(o.clamp_max);
    tree.setOccupancyThres(o.occupied_threshold);
  }
  octomap::OcTree tree;
  double z = 0.0;
  octomap::KeySet free_cells, occupied_cells;  // per-scan scratch (kept to reuse the buckets)
  bool dirty = false;                          // lazy updates since the last compact()
  int scans_since_compact = 0;
};

namespace {
constexpr int kCompactEvery = 25;  // scans between inner-node updates + pruning (bounds memory)
}  // namespace

void ObstacleMap::compact() const {
  if (!impl_->dirty) return;
  impl_->tree.updateInnerOccupancy();
  impl_->tree.prune();
  impl_->dirty = false;
  impl_->scans_since_compact = 0;
}

ObstacleMap::ObstacleMap(ObstacleMapOptions options) : opt_(options), impl_(std::make_unique<Impl>(opt_)) {
  impl_->z = 0.5 * opt_.resolution;  // the middle of the z = 0 layer
}
ObstacleMap::~ObstacleMap() = default;
ObstacleMap::ObstacleMap(ObstacleMap&&) noexcept = default;
ObstacleMap& ObstacleMap::operator=(ObstacleMap&&) noexcept = default;

void ObstacleMap::clear() {
  impl_->tree.clear();
  impl_->dirty = false;
  impl_->scans_since_compact = 0;
}
bool ObstacleMap::empty() const { return impl_->tree.size() == 0; }

ScanInsertStats ObstacleMap::insertScan(const LaserScan& scan, const Pose2& map_from_vehicle) {
  ScanInsertStats st;
  st.beams = scan.size();
  const Pose2 map_from_laser = map_from_vehicle * scan.vehicle_from_laser;
  const float z = static_cast<float>(impl_->z);
  const octomap::point3d origin(static_cast<float>(map_from_laser.x), static_cast<float>(map_from_laser.y), z);
  octomap::Pointcloud cloud;
  cloud.reserve(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r)) {  // NaN/inf: no information, skipped (counted)
      ++st.skipped;
      continue;
    }
    const double a = scan.angle(i);
    if (scan.valid(i)) {
      const Vec2 p = map_from_laser * Vec2(r * std::cos(a), r * std::sin(a));
      cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), z);
      ++st.hits;
    } else {
      ++st.no_return;
      if (opt_.no_return_free_m > 0 && r >= scan.range_max) {
        const double f = opt_.no_return_free_m;
        const Vec2 p = map_from_laser * Vec2((f + opt_.resolution) * std::cos(a), (f + opt_.resolution) * std::sin(a));
        for (int layer = 0; layer < 2; ++layer) {
          const float dz = static_cast<float>(layer * opt_.resolution);
          impl_->tree.insertRay(origin + octomap::point3d(0, 0, dz),
                                octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), z + dz), f);
        }
      }
    }
  }
  if (cloud.size() > 0) {
    // One ray cast per beam (computeUpdate: each cell once per scan, hits win over free), then the
    // same keys in both layers with lazy evaluation (no inner-node update per cell); inner nodes
    // are brought up to date and uniform regions pruned every kCompactEvery scans and before any
    // query of the whole tree (compact()). Point queries read leaves, which are always current.
    auto& tree = impl_->tree;
    impl_->free_cells.clear();
    impl_->occupied_cells.clear();
    tree.computeUpdate(cloud, origin, impl_->free_cells, impl_->occupied_cells, opt_.max_range);
    for (const auto& k : impl_->free_cells) {
      if (impl_->occupied_cells.count(k)) continue;
      octomap::OcTreeKey twin = k;
      twin[2] = static_cast<octomap::key_type>(twin[2] + 1);
      tree.updateNode(k, false, true);
      tree.updateNode(twin, false, true);
    }
    for (const auto& k : impl_->occupied_cells) {
      octomap::OcTreeKey twin = k;
      twin[2] = static_cast<octomap::key_type>(twin[2] + 1);
      tree.updateNode(k, true, true);
      tree.updateNode(twin, true, true);
    }
    impl_->dirty = true;
    if (++impl_->scans_since_compact >= kCompactEvery) compact();
  }
  return st;
}

void ObstacleMap::insertRay(const Vec2& from, const Vec2& to, bool hit) {
  for (int layer = 0; layer < 2; ++layer) insertRayLayer(from, to, hit, layer);
}

void ObstacleMap::insertRayLayer(const Vec2& from, const Vec2& to, bool hit, int layer) {
  const float z = static_cast<float>(impl_->z + layer * opt_.resolution);
  const octomap::point3d o(static_cast<float>(from.x()), static_cast<float>(from.y()), z);
  const octomap::point3d e(static_cast<float>(to.x()), static_cast<float>(to.y()), z);
  if (hit) {
    impl_->tree.insertRay(o, e, opt_.max_range);
  } else {
    octomap::KeyRay ray;
    if (impl_->tree.computeRayKeys(o, e, ray))
      for (const auto& k : ray) impl_->tree.updateNode(k, false);
  }
}

std::optional<double> ObstacleMap::occupancy(const Vec2& p) const {
  const octomap::OcTreeNode* n = impl_->tree.search(p.x(), p.y(), impl_->z);
  if (!n) return std::nullopt;
  return n->getOccupancy();
}

bool ObstacleMap::isOccupied(const Vec2& p) const {
  const auto o = occupancy(p);
  return o && *o > opt_.occupied_threshold;
}

OccupancyGrid ObstacleMap::toGrid(const GridGeometry* geometry) const {
  OccupancyGrid g;
  const double res = opt_.resolution;
  compact();
  auto& tree = impl_->tree;
  if (geometry) {
    g.geometry = *geometry;
  } else {
    if (tree.size() == 0) {
      g.geometry.resolution = res;
      return g;
    }
    double x0, y0, z0, x1, y1, z1;
    tree.getMetricMin(x0, y0, z0);
    tree.getMetricMax(x1, y1, z1);
    const double cx0 = std::floor(x0 / res + 1e-6), cy0 = std::floor(y0 / res + 1e-6);
    const double cx1 = std::ceil(x1 / res - 1e-6), cy1 = std::ceil(y1 / res - 1e-6);
    g.geometry.resolution = res;
    g.geometry.origin = Vec2(cx0 * res, cy0 * res);
    g.geometry.width = static_cast<int>(cx1 - cx0);
    g.geometry.height = static_cast<int>(cy1 - cy0);
  }
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kUnknown);
  const GridGeometry& G = g.geometry;
  const double thr = tree.getOccupancyThresLog();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double half = 0.5 * it.getSize();
    const octomap::point3d c = it.getCoordinate();
    if (c.z() - half > impl_->z || c.z() + half < impl_->z) continue;
    const std::uint8_t v = it->getLogOdds() > thr ? OccupancyGrid::kOccupied : OccupancyGrid::kFree;
    // The leaf covers [c - half, c + half); fill every output cell whose centre lies inside.
    const int c0 = std::max(0, static_cast<int>(std::ceil((c.x() - half - G.origin.x()) / G.resolution - 0.5)));
    const int c1 = std::min(G.width - 1, static_cast<int>(std::ceil((c.x() + half - G.origin.x()) / G.resolution - 0.5)) - 1);
    const int r0 = std::max(0, static_cast<int>(std::ceil((c.y() - half - G.origin.y()) / G.resolution - 0.5)));
    const int r1 = std::min(G.height - 1, static_cast<int>(std::ceil((c.y() + half - G.origin.y()) / G.resolution - 0.5)) - 1);
    for (int r = r0; r <= r1; ++r)
      for (int col = c0; col <= c1; ++col) g.cells[G.index(col, r)] = v;
  }
  return g;
}

std::size_t ObstacleMap::leafCount() const {
  compact();
  return impl_->tree.getNumLeafNodes();
}
std::size_t ObstacleMap::memoryBytes() const {
  compact();
  return impl_->tree.memoryUsage();
}

}  // namespace bisnav
