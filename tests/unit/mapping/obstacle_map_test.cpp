// Obstacle map (issue 4 §3 tests): PGM export of a synthetic room equals the expected image,
// moving pedestrians do not stay, the map extends in any direction, bad ranges are skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "navigation/mapping/map_export.hpp"
#include "navigation/mapping/obstacle_map.hpp"
#include "server/runtime/grid_io.hpp"

namespace bisnav {
namespace {

// A closed room of axis-aligned walls; ranges by exact ray casting against the wall lines.
struct Room {
  double x0, y0, x1, y1;  // wall lines
  double cast(const Vec2& o, double a) const {
    const double c = std::cos(a), s = std::sin(a);
    double best = std::numeric_limits<double>::infinity();
    auto consider = [&](double t) {
      if (t > 1e-9 && t < best) best = t;
    };
    if (std::abs(c) > 1e-12) {
      consider((x0 - o.x()) / c);
      consider((x1 - o.x()) / c);
    }
    if (std::abs(s) > 1e-12) {
      consider((y0 - o.y()) / s);
      consider((y1 - o.y()) / s);
    }
    return best;
  }
};

LaserScan scanFrom(const Room& room, const Pose2& pose, int beams = 3600) {
  LaserScan s;
  s.angle_min = -kPi;
  s.angle_increment = 2 * kPi / beams;
  s.range_max = 50;
  for (int i = 0; i < beams; ++i) s.ranges.push_back(static_cast<float>(room.cast(pose.translation(), pose.theta + s.angle(static_cast<std::size_t>(i)))));
  return s;
}

std::vector<std::uint8_t> readPgmPixels(const std::string& path, int& w, int& h) {
  std::ifstream f(path, std::ios::binary);
  std::string magic;
  int maxv = 0;
  f >> magic >> w >> h >> maxv;
  f.get();
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  f.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  EXPECT_EQ(magic, "P5");
  EXPECT_EQ(maxv, 255);
  return px;
}

// Room walls through cell CENTRES (x = 0.025 + 0.05 k) so every hit falls inside the wall cell.
// Expected image: the wall ring occupied (0), the inside free (254), nothing outside.
TEST(ObstacleMap, PgmExportOfSyntheticRoomEqualsExpectedImage) {
  const double res = 0.05;
  const Room room{0.025, 0.025, 0.025 + 40 * res, 0.025 + 30 * res};  // 2.0 m x 1.5 m inside
  ObstacleMap map(ObstacleMapOptions{res, 0.7, 0.4, 0.12, 0.97, 0.5, 30.0, 0.0});
  for (const Pose2& p : {Pose2{1.0, 0.75, 0.0}, Pose2{0.4, 0.4, 1.0}, Pose2{1.6, 1.1, -2.0}, Pose2{0.4, 1.2, 0.3},
                         Pose2{1.7, 0.3, 2.5}})
    for (int rep = 0; rep < 3; ++rep) map.insertScan(scanFrom(room, p), p);
  const OccupancyGrid grid = map.toGrid();
  ASSERT_EQ(grid.geometry.width, 41);
  ASSERT_EQ(grid.geometry.height, 31);
  EXPECT_NEAR(grid.geometry.origin.x(), 0.0, 1e-9);
  EXPECT_NEAR(grid.geometry.origin.y(), 0.0, 1e-9);
  const auto dir = std::filesystem::temp_directory_path() / ("bisnav_room_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string yaml = (dir / "room.yaml").string();
  ASSERT_TRUE(writeRosMap(grid, yaml).ok());
  int w = 0, h = 0;
  const auto px = readPgmPixels((dir / "room.pgm").string(), w, h);
  ASSERT_EQ(w, 41);
  ASSERT_EQ(h, 31);
  int mismatches = 0;
  for (int row = 0; row < h; ++row)
    for (int c = 0; c < w; ++c) {
      const int gr = h - 1 - row;  // image row 0 = top
      const bool wall = c == 0 || c == 40 || gr == 0 || gr == 30;
      const std::uint8_t expected = wall ? 0 : 254;
      const std::uint8_t got = px[static_cast<std::size_t>(row) * static_cast<std::size_t>(w) + static_cast<std::size_t>(c)];
      if (got != expected) {
        ++mismatches;
        ADD_FAILURE() << "pixel (" << c << ", " << row << ") = " << int(got) << ", expected " << int(expected);
        if (mismatches > 10) return;
      }
    }
  // The pixmap export agrees with the PGM file byte for byte.
  const Pixmap pm = toPixmap(grid);
  EXPECT_EQ(pm.pixels, px);
  std::filesystem::remove_all(dir);
}

TEST(ObstacleMap, MovingPedestrianDoesNotStay) {
  ObstacleMap map;
  const Vec2 sensor(0, 0);
  const Vec2 wall(10, 0), ped(5, 0);
  for (int k = 0; k < 20; ++k) map.insertRay(sensor, wall, true);
  // A pedestrian stands at 5 m for 2 s of scans, then walks away.
  for (int k = 0; k < 15; ++k) map.insertRay(sensor, ped, true);
  EXPECT_TRUE(map.isOccupied(ped));
  for (int k = 0; k < 6; ++k) map.insertRay(sensor, wall, true);
  EXPECT_FALSE(map.isOccupied(ped)) << "clamped occupancy must clear within 6 scans";
  EXPECT_TRUE(map.isOccupied(wall));
}

TEST(ObstacleMap, ExtendsInAnyDirectionAndSkipsBadRanges) {
  ObstacleMap map;
  LaserScan s;
  s.angle_min = -0.1;
  s.angle_increment = 0.01;
  s.range_max = 30;
  for (int i = 0; i < 21; ++i) s.ranges.push_back(8.0f);
  s.ranges[3] = std::numeric_limits<float>::quiet_NaN();
  s.ranges[4] = std::numeric_limits<float>::infinity();
  for (const Pose2& p : {Pose2{0, 0, 0}, Pose2{-500, 200, kPi}, Pose2{300, -700, -1.5}}) {
    const auto st = map.insertScan(s, p);
    EXPECT_EQ(st.skipped, 2u);
    EXPECT_EQ(st.hits, 19u);
    EXPECT_TRUE(map.isOccupied(p * Vec2(8.0, 0)));
    EXPECT_FALSE(map.isOccupied(p * Vec2(4, 0)));
    ASSERT_TRUE(map.occupancy(p * Vec2(4, 0)).has_value());
  }
  // A scan of only NaNs changes nothing and does not crash.
  LaserScan bad = s;
  for (auto& r : bad.ranges) r = std::numeric_limits<float>::quiet_NaN();
  const std::size_t before = map.leafCount();
  EXPECT_EQ(map.insertScan(bad, {}).skipped, bad.size());
  EXPECT_EQ(map.leafCount(), before);
}

TEST(MapExport, ResampleKeepsObstaclesAndGrowDilates) {
  OccupancyGrid g;
  g.geometry.width = 40;
  g.geometry.height = 40;
  g.geometry.resolution = 0.05;
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kFree);
  g.cells[g.geometry.index(20, 20)] = OccupancyGrid::kOccupied;
  const OccupancyGrid c = resampleGrid(g, 0.2);
  ASSERT_EQ(c.geometry.width, 10);
  EXPECT_EQ(c.at(5, 5), OccupancyGrid::kOccupied);
  EXPECT_EQ(c.at(2, 2), OccupancyGrid::kFree);
  const GrownMap gm = growMap(g, 0.3);
  EXPECT_EQ(gm.grown.at(20 + 5, 20), OccupancyGrid::kOccupied);  // 0.25 m away
  EXPECT_EQ(gm.grown.at(20 + 8, 20), OccupancyGrid::kFree);      // 0.40 m away
  EXPECT_NEAR(gm.clearance.at(g.geometry.cellCentre(28, 20)), 0.40, 0.03);
  const Pixmap pm = toPixmap(g);
  EXPECT_EQ(pm.at(20, 40 - 1 - 20), 0);
  EXPECT_EQ(pm.at(0, 0), 254);
}

}  // namespace
}  // namespace bisnav
