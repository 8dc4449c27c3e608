#include "navigation/mapping/distance_field.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace bisnav {

DistanceField buildDistanceField(const OccupancyGrid& grid) {
  DistanceField f;
  f.geometry = grid.geometry;
  const GridGeometry& g = grid.geometry;
  if (g.width <= 0 || g.height <= 0 || grid.cells.size() != g.cells()) {
    f.geometry.width = f.geometry.height = 0;
    return f;
  }
  // One obstacle cell of padding all round: outside the grid counts as obstacle (grid.hpp).
  cv::Mat free_mask = cv::Mat::zeros(g.height + 2, g.width + 2, CV_8UC1);
  for (int r = 0; r < g.height; ++r) {
    auto* row = free_mask.ptr<std::uint8_t>(r + 1);
    for (int c = 0; c < g.width; ++c) row[c + 1] = grid.cells[g.index(c, r)] == OccupancyGrid::kFree ? 255 : 0;
  }
  cv::Mat dist;
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  f.dist.resize(g.cells());
  const auto res = static_cast<float>(g.resolution);
  for (int r = 0; r < g.height; ++r) {
    const auto* row = dist.ptr<float>(r + 1);
    // distanceTransform measures to the nearest obstacle cell's centre; subtract half a cell so
    // the value is the distance to the obstacle's edge (conservative by up to half a cell).
    for (int c = 0; c < g.width; ++c) {
      const float d = row[c + 1] > 0.f ? (row[c + 1] - 0.5f) * res : 0.f;
      f.dist[g.index(c, r)] = d;
    }
  }
  return f;
}

}  // namespace bisnav
