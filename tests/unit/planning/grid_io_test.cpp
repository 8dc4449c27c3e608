// Grid files and the distance field (issue 5): ROS map round trip, Moving AI, TPCAP re-centring,
// file:line errors.
#include "server/runtime/grid_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "navigation/mapping/distance_field.hpp"

namespace bisnav {
namespace {

std::string tmpFile(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("bisnav_plan_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(DistanceField, DistanceToObstacleEdge) {
  OccupancyGrid g;
  g.geometry = {40, 20, 0.1, Vec2(-1, -1)};
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kFree);
  g.cells[g.geometry.index(20, 10)] = OccupancyGrid::kOccupied;  // cell centre (1.05, 0.05)
  const DistanceField f = buildDistanceField(g);
  EXPECT_FLOAT_EQ(f.dist[g.geometry.index(20, 10)], 0.0f);
  EXPECT_NEAR(f.dist[g.geometry.index(25, 10)], 0.45, 1e-3);  // 5 cells away, minus half a cell
  EXPECT_NEAR(f.dist[g.geometry.index(0, 10)], 0.05, 1e-3);   // the border counts as obstacle
  EXPECT_EQ(f.at(Vec2(100, 100)), 0.0);
  EXPECT_EQ(buildDistanceField(OccupancyGrid{}).geometry.cells(), 0u);
}

TEST(GridIo, RosMapRoundTrip) {
  OccupancyGrid g;
  g.geometry = {7, 5, 0.05, Vec2(-1.5, 2.0)};
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kFree);
  g.cells[g.geometry.index(1, 0)] = OccupancyGrid::kOccupied;
  g.cells[g.geometry.index(6, 4)] = OccupancyGrid::kUnknown;
  const std::string y = tmpFile("rt.yaml", "");
  ASSERT_TRUE(writeRosMap(g, y).ok());
  auto r = readRosMap(y);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->geometry.width, 7);
  EXPECT_EQ(r->geometry.height, 5);
  EXPECT_NEAR(r->geometry.origin.x(), -1.5, 1e-12);
  EXPECT_EQ(r->cells, g.cells);
}

TEST(GridIo, RosMapBadKeyNamesFileAndLine) {
  const std::string y = tmpFile("bad.yaml", "image: x.pgm\nresolution: -2\norigin: [0, 0, 0]\n");
  auto r = readRosMap(y);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(":2"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("resolution"), std::string::npos) << r.error().message;
}

TEST(GridIo, MovingAi) {
  const std::string m = tmpFile("m.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\n..T\n");
  auto r = readMovingAiMap(m, 0.5);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->at(1, 1), OccupancyGrid::kOccupied);  // '@' in the top row (row 1 from the bottom)
  EXPECT_EQ(r->at(2, 0), OccupancyGrid::kOccupied);
  EXPECT_EQ(r->at(0, 0), OccupancyGrid::kFree);
  EXPECT_EQ(movingAiCellCentre(*r, 1, 0), Vec2(0.75, 0.75));
  const std::string bad = tmpFile("b.map", "type octile\nheight 2\nwidth 3\nmap\n.@.\n..\n");
  auto e = readMovingAiMap(bad, 0.5);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("b.map:6"), std::string::npos) << e.error().message;
  EXPECT_FALSE(readMovingAiMap(m, 0.0).ok());
}

TEST(GridIo, TpcapHugeCoordinatesAreRecentred) {
  // A 2 m square obstacle 5 m east of the start, all offset by 5e9 m.
  const double X = 5e9, Y = -3.5e8;
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%.6f,%.6f,0.1,%.6f,%.6f,0.2,1,4,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\r\n", X, Y,
                X + 10, Y + 1, X + 5, Y - 1, X + 7, Y - 1, X + 7, Y + 1, X + 5, Y + 1);
  auto r = readTpcapCase(tmpFile("c.csv", buf), 0.05, 3.0);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_NEAR(r->start.x, 0.0, 1e-6);
  EXPECT_NEAR(r->goal.x, 10.0, 1e-5);
  EXPECT_NEAR(r->goal.theta, 0.2, 1e-12);
  const auto& g = r->grid.geometry;
  EXPECT_EQ(r->grid.at(g.col(6.0), g.row(0.0)), OccupancyGrid::kOccupied);
  EXPECT_EQ(r->grid.at(g.col(3.0), g.row(0.0)), OccupancyGrid::kFree);
  auto e = readTpcapCase(tmpFile("d.csv", "1,2,3,4,5,6,1,4,0,0,1,x,1,1,0,1\n"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("field 12"), std::string::npos) << e.error().message;
  EXPECT_NE(e.error().message.find(":1"), std::string::npos);
}

}  // namespace
}  // namespace bisnav
