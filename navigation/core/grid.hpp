#pragma once
// Plain 2-D grids shared between mapping (producer) and planning (consumer). Row-major, row 0 at
// the BOTTOM (y = origin.y), column 0 at x = origin.x; cell (c, r) covers
// [origin + (c, r) * resolution, origin + (c+1, r+1) * resolution). No OpenCV here.
#include <cmath>
#include <cstdint>
#include <vector>

#include "navigation/core/pose2.hpp"

namespace bisnav {

struct GridGeometry {
  int width = 0;            // cells
  int height = 0;           // cells
  double resolution = 0.05; // m per cell
  Vec2 origin = Vec2::Zero();  // m, map-frame position of the corner of cell (0, 0)

  bool contains(int c, int r) const { return c >= 0 && r >= 0 && c < width && r < height; }
  bool containsPoint(const Vec2& p) const {
    const double cx = (p.x() - origin.x()) / resolution, cy = (p.y() - origin.y()) / resolution;
    return cx >= 0.0 && cy >= 0.0 && cx < width && cy < height;
  }
  int col(double x) const { return static_cast<int>(std::floor((x - origin.x()) / resolution)); }
  int row(double y) const { return static_cast<int>(std::floor((y - origin.y()) / resolution)); }
  Vec2 cellCentre(int c, int r) const {
    return origin + Vec2((c + 0.5) * resolution, (r + 0.5) * resolution);
  }
  std::size_t index(int c, int r) const {
    return static_cast<std::size_t>(r) * static_cast<std::size_t>(width) + static_cast<std::size_t>(c);
  }
  std::size_t cells() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
};

// Occupancy: 0 = free, 100 = occupied, 255 = unknown (ROS's -1).
struct OccupancyGrid {
  static constexpr std::uint8_t kFree = 0, kOccupied = 100, kUnknown = 255;
  GridGeometry geometry;
  std::vector<std::uint8_t> cells;  // geometry.cells() values

  std::uint8_t at(int c, int r) const { return geometry.contains(c, r) ? cells[geometry.index(c, r)] : kUnknown; }
};

// Euclidean distance (m) from each cell centre to the nearest occupied-or-unknown cell (0 inside
// obstacles). Produced by navigation/mapping (distance transform), queried by planning for the
// footprint check. Outside the grid the distance is 0 (treated as obstacle).
struct DistanceField {
  GridGeometry geometry;
  std::vector<float> dist;  // m, geometry.cells() values

  // Bilinear interpolation between cell centres; 0 outside the grid.
  double at(const Vec2& p) const {
    const double fx = (p.x() - geometry.origin.x()) / geometry.resolution - 0.5;
    const double fy = (p.y() - geometry.origin.y()) / geometry.resolution - 0.5;
    const int c0 = static_cast<int>(std::floor(fx)), r0 = static_cast<int>(std::floor(fy));
    if (c0 < 0 || r0 < 0 || c0 + 1 >= geometry.width || r0 + 1 >= geometry.height) {
      const int c = geometry.col(p.x()), r = geometry.row(p.y());
      return geometry.contains(c, r) ? dist[geometry.index(c, r)] : 0.0;
    }
    const double ax = fx - c0, ay = fy - r0;
    const double d00 = dist[geometry.index(c0, r0)], d10 = dist[geometry.index(c0 + 1, r0)];
    const double d01 = dist[geometry.index(c0, r0 + 1)], d11 = dist[geometry.index(c0 + 1, r0 + 1)];
    return (1 - ay) * ((1 - ax) * d00 + ax * d10) + ay * ((1 - ax) * d01 + ax * d11);
  }
};

}  // namespace bisnav
