// withRecentObstacles / RecentScans (server/runtime/replan_obstacles.hpp).
#include "server/runtime/replan_obstacles.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "navigation/mapping/distance_field.hpp"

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

// The CyCab's footprint box (R frame): 0.35 m behind R, 1.55 m ahead, 0.6 m to each side.
const FootprintBox kBox{-0.35, 1.55, 0.6};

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
  EXPECT_EQ(withRecentObstacles(g, one, kBox, {car}).cells[hit], OccupancyGrid::kFree);
  const std::vector<ScanAt> two{{beam(5.0f), car}, {beam(5.0f), car}};
  const OccupancyGrid out = withRecentObstacles(g, two, kBox, {car});
  EXPECT_EQ(out.cells[hit], OccupancyGrid::kOccupied);
  int occupied = 0;
  for (auto c : out.cells) occupied += c == OccupancyGrid::kOccupied;
  EXPECT_EQ(occupied, 1);
}

TEST(ReplanObstacles, NothingIsAddedInTheFootprintAtStartAndGoalNorBeyondTheRangeLimit) {
  const OccupancyGrid g = freeGrid();
  const GridGeometry& geo = g.geometry;
  const Pose2 car{2.05, 5.05, 0.0};
  // A pedestrian touching the front bumper (1.6 m ahead of R: inside the box grown by 0.1 m and a cell;
  // the former 1.6 m disc around R would have kept it).
  const std::vector<ScanAt> near{{beam(1.6f), car}, {beam(1.6f), car}};
  for (auto c : withRecentObstacles(g, near, kBox, {car}).cells) EXPECT_EQ(c, OccupancyGrid::kFree);
  // 0.15 m beyond the grown box (0.35 m beyond the bumper) it is an obstacle.
  const std::vector<ScanAt> ahead{{beam(1.9f), car}, {beam(1.9f), car}};
  EXPECT_EQ(withRecentObstacles(g, ahead, kBox, {car}).cells[geo.index(geo.col(2.05 + 1.9), geo.row(5.05))], OccupancyGrid::kOccupied);
  // Someone standing where the car is to stop (the goal) does not block the goal's footprint.
  const Pose2 goal{5.05, 5.05, M_PI / 2.0};  // footprint along +y from (5.05, 4.70) to (5.05, 6.60)
  const std::vector<ScanAt> at_goal{{beam(3.0f), car}, {beam(3.0f), car}};
  EXPECT_EQ(withRecentObstacles(g, at_goal, kBox, {car}).cells[geo.index(geo.col(5.05), geo.row(5.05))], OccupancyGrid::kOccupied);
  EXPECT_EQ(withRecentObstacles(g, at_goal, kBox, {car, goal}).cells[geo.index(geo.col(5.05), geo.row(5.05))], OccupancyGrid::kFree);
  const std::vector<ScanAt> far{{beam(16.0f), car}, {beam(16.0f), car}};
  for (auto c : withRecentObstacles(g, far, kBox, {car}).cells) EXPECT_EQ(c, OccupancyGrid::kFree);
  // Stored obstacles near the car stay.
  OccupancyGrid stored = g;
  stored.cells[g.geometry.index(21, 50)] = OccupancyGrid::kOccupied;
  EXPECT_EQ(withRecentObstacles(stored, {}, kBox, {car}).cells[g.geometry.index(21, 50)], OccupancyGrid::kOccupied);
}

TEST(ReplanObstacles, UnexplainedCellsGrowByThePeopleMarginMappedOnesDoNot) {
  // A pedestrian (unmapped) straight ahead at 5 m and a wall the stored map has, 5 m to the left
  // (seen 0.1 m off its stored cell, as a localisation error would place it).
  OccupancyGrid stored = freeGrid();
  const GridGeometry& geo = stored.geometry;
  for (int c = 0; c < geo.width; ++c) stored.cells[geo.index(c, geo.row(9.55))] = OccupancyGrid::kOccupied;
  const DistanceField field = buildDistanceField(stored);
  const Pose2 car{2.05, 5.05, 0.0};
  auto scan = std::make_shared<LaserScan>();
  scan->angle_min = 0.0;
  scan->angle_increment = static_cast<float>(M_PI / 2.0);
  scan->ranges = {5.0f, 4.4f};  // ahead: the person; left: the wall's return 0.1 m short
  scan->vehicle_from_laser = Pose2{0.0, 0.0, 0.0};
  const std::vector<ScanAt> scans{{scan, car}, {scan, car}};
  RecentObstacleOptions o;
  o.live_margin_m = 1.0;
  const OccupancyGrid out = withRecentObstacles(stored, scans, kBox, {car}, o, &field);
  const auto occ = [&](double x, double y) { return out.cells[geo.index(geo.col(x), geo.row(y))] == OccupancyGrid::kOccupied; };
  EXPECT_TRUE(occ(7.05, 5.05));   // the person
  EXPECT_TRUE(occ(6.15, 5.05));   // grown by the margin towards the car
  EXPECT_TRUE(occ(7.05, 5.95));
  EXPECT_FALSE(occ(5.85, 5.05));  // beyond the margin
  EXPECT_TRUE(occ(2.05, 9.45));   // the wall's return is explained by the map: added, not grown
  EXPECT_FALSE(occ(2.05, 8.95));
  EXPECT_FALSE(occ(3.05, 5.05));  // the car's footprint stays free
  // Without the field (no way to tell the wall from a person) both grow; margin 0 = the old rule.
  EXPECT_TRUE(withRecentObstacles(stored, scans, kBox, {car}, o).cells[geo.index(geo.col(2.05), geo.row(8.95))] == OccupancyGrid::kOccupied);
  o.live_margin_m = 0.0;
  EXPECT_FALSE(withRecentObstacles(stored, scans, kBox, {car}, o, &field).cells[geo.index(geo.col(6.15), geo.row(5.05))] == OccupancyGrid::kOccupied);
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
