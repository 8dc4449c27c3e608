// Pixmap export and grown map (see map_export.hpp).
#include "navigation/mapping/map_export.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "navigation/mapping/distance_field.hpp"

namespace bisnav {

OccupancyGrid resampleGrid(const OccupancyGrid& in, double resolution) {
  const GridGeometry& G = in.geometry;
  if (resolution <= 0 || std::abs(resolution - G.resolution) < 1e-12 || G.cells() == 0) return in;
  OccupancyGrid out;
  out.geometry.resolution = resolution;
  out.geometry.origin = G.origin;
  out.geometry.width = std::max(1, static_cast<int>(std::ceil(G.width * G.resolution / resolution - 1e-9)));
  out.geometry.height = std::max(1, static_cast<int>(std::ceil(G.height * G.resolution / resolution - 1e-9)));
  const std::size_t n = out.geometry.cells();
  std::vector<int> occ(n, 0), fre(n, 0), tot(n, 0);
  for (int r = 0; r < G.height; ++r)
    for (int c = 0; c < G.width; ++c) {
      const Vec2 p = G.cellCentre(c, r);
      const int oc = out.geometry.col(p.x()), orow = out.geometry.row(p.y());
      if (!out.geometry.contains(oc, orow)) continue;
      const std::size_t k = out.geometry.index(oc, orow);
      const std::uint8_t v = in.cells[G.index(c, r)];
      ++tot[k];
      if (v == OccupancyGrid::kFree) ++fre[k];
      else if (v != OccupancyGrid::kUnknown) ++occ[k];
    }
  out.cells.assign(n, OccupancyGrid::kUnknown);
  for (std::size_t k = 0; k < n; ++k) {
    if (occ[k] > 0) out.cells[k] = OccupancyGrid::kOccupied;
    else if (tot[k] > 0 && 2 * fre[k] >= tot[k]) out.cells[k] = OccupancyGrid::kFree;
  }
  return out;
}

Pixmap toPixmap(const OccupancyGrid& grid_in, double resolution) {
  const OccupancyGrid grid = resampleGrid(grid_in, resolution);
  const GridGeometry& G = grid.geometry;
  Pixmap p;
  p.width = G.width;
  p.height = G.height;
  p.resolution = G.resolution;
  p.origin = G.origin;
  if (G.cells() == 0) return p;
  // Grid rows go up from the bottom; image rows go down from the top: flip.
  cv::Mat img(G.height, G.width, CV_8UC1);
  for (int r = 0; r < G.height; ++r) {
    auto* row = img.ptr<std::uint8_t>(G.height - 1 - r);
    for (int c = 0; c < G.width; ++c) {
      const std::uint8_t v = grid.cells[G.index(c, r)];
      row[c] = v == OccupancyGrid::kFree ? 254 : (v == OccupancyGrid::kUnknown ? 205 : 0);
    }
  }
  p.pixels.assign(img.datastart, img.dataend);
  return p;
}

GrownMap growMap(const OccupancyGrid& grid, double radius_m) {
  GrownMap g;
  g.radius_m = radius_m;
  g.clearance = buildDistanceField(grid);
  g.grown = grid;
  for (std::size_t k = 0; k < grid.cells.size(); ++k) {
    if (grid.cells[k] == OccupancyGrid::kFree && g.clearance.dist[k] < radius_m) g.grown.cells[k] = OccupancyGrid::kOccupied;
  }
  return g;
}

}  // namespace bisnav
