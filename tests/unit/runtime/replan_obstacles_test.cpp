// withRecentObstacles / RecentScans (server/runtime/replan_obstacles.hpp).
#include "server/runtime/replan_obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bisnav {
namespace {

OccupancyGrid freeGrid() {
  OccupancyGrid g;
  g.geometry.origin = Vec2(0.0, 0.0);
  g.geometry.resolution = 0.1;
  g.geometry.width = 200;
  g.geometry.height = 100;
  g.cells.assign(static_cast<std::size_t>(g.geometry.width * g.geometry.height), OccupancyGrid::kFree);
  return g;
}

// One beam straight ahead of R (laser at R) hitting at `range`.
std::shared_ptr<const LaserScan> beam(float range) {
  auto s = std::make_shared<LaserScan>();
  s->angle_min = 0.0;
  s->angle_increment = 0.01;
  s->ranges = {range};
  s->vehicle_from_laser = Pose2{0.0, 0.0, 0.0};
  return s;
}

TEST(ReplanObstacles, CellSeenInTwoScansBecomesOccupiedOneScanDoesNot) {
  const OccupancyGrid g = freeGrid();
  const Pose2 car{2.05, 5.05, 0.0};
  const GridGeometry& geo = g.geometry;
  const std::size_t hit = geo.index(geo.col(2.05 + 5.0), geo.row(5.05));
  const std::vector<ScanAt> one{{beam(5.0f), car}};
  EXPECT_EQ(withRecentObstacles(g, one, car).cells[hit], OccupancyGrid::kFree);
  const std::vector<ScanAt> two{{beam(5.0f), car}, {beam(5.0f), car}};
  const OccupancyGrid out = withRecentObstacles(g, two, car);
  EXPECT_EQ(out.cells[hit], OccupancyGrid::kOccupied);
  int occupied = 0;
  for (auto c : out.cells) occupied += c == OccupancyGrid::kOccupied;
  EXPECT_EQ(occupied, 1);
}

TEST(ReplanObstacles, NothingIsAddedAroundTheCarNorBeyondTheRangeLimit) {
  const OccupancyGrid g = freeGrid();
  const Pose2 car{2.05, 5.05, 0.0};
  const std::vector<ScanAt> near{{beam(1.0f), car}, {beam(1.0f), car}};
  for (auto c : withRecentObstacles(g, near, car).cells) EXPECT_EQ(c, OccupancyGrid::kFree);
  const std::vector<ScanAt> far{{beam(16.0f), car}, {beam(16.0f), car}};
  for (auto c : withRecentObstacles(g, far, car).cells) EXPECT_EQ(c, OccupancyGrid::kFree);
  // Stored obstacles near the car stay.
  OccupancyGrid stored = g;
  stored.cells[g.geometry.index(21, 50)] = OccupancyGrid::kOccupied;
  EXPECT_EQ(withRecentObstacles(stored, {}, car).cells[g.geometry.index(21, 50)], OccupancyGrid::kOccupied);
}

TEST(ReplanObstacles, RecentScansKeepsTheNewestInOrder) {
  RecentScans r;
  EXPECT_TRUE(r.snapshot().empty());
  for (int i = 0; i < 6; ++i) r.add(beam(static_cast<float>(i + 1)), Pose2{static_cast<double>(i), 0.0, 0.0});
  const auto s = r.snapshot();
  ASSERT_EQ(s.size(), RecentScans::kCapacity);
  for (std::size_t k = 0; k < s.size(); ++k) EXPECT_DOUBLE_EQ(s[k].map_from_vehicle.x, 2.0 + static_cast<double>(k));
  r.clear();
  EXPECT_TRUE(r.snapshot().empty());
}

}  // namespace
}  // namespace bisnav
