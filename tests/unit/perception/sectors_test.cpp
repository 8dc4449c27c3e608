// N-sector nearest distances from a LaserScan (input of the avoidance, tech-notes §3).
#include "navigation/perception/sectors.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bisnav {
namespace {

LaserScan frontScan(float fill = 30.0f) {
  LaserScan s;
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / 360;  // 181 x 0.5°
  s.ranges.assign(361, fill);
  s.range_max = 50.0f;
  return s;
}

TEST(Sectors, EmptyScanReadsMaxDistance) {
  auto s = frontScan(std::nanf(""));
  SectorDistances d;
  computeSectorDistances(s, {}, d);
  ASSERT_EQ(d.count, 8);
  for (double x : d.view()) EXPECT_EQ(x, 10.0);
}

TEST(Sectors, NearestRangePerSectorAndSideConvention) {
  auto s = frontScan();
  s.ranges[180 + 30] = 1.5f;   // +15°  -> sector 5 (index 4, front-left)
  s.ranges[180 + 32] = 1.2f;   // +16°  -> same sector, nearer
  s.ranges[180 - 10] = 0.7f;   // -5°   -> index 3 (front-right)
  s.ranges[0] = 2.0f;          // -90°  -> index 0
  s.ranges[360] = 3.0f;        // +90°  -> index 7
  s.ranges[100] = 0.05f;       // the car itself: ignored
  SectorDistances d;
  computeSectorDistances(s, {}, d);
  EXPECT_FLOAT_EQ(d.d[4], 1.2f);
  EXPECT_FLOAT_EQ(d.d[3], 0.7f);
  EXPECT_FLOAT_EQ(d.d[0], 2.0f);
  EXPECT_FLOAT_EQ(d.d[7], 3.0f);
  EXPECT_EQ(d.d[1], 10.0);  // beyond max_distance reads max_distance
}

TEST(Sectors, ABlindedSectorReadsZero) {
  // A pedestrian pressed against the laser window: every beam of sectors 3 and 4 (-22.5..+22.5 deg)
  // returns 0..0.02 m. Those sectors are blocked, not free; a stray self-hit elsewhere is ignored.
  auto s = frontScan();
  for (int i = 180 - 45; i < 180 + 45; ++i) s.ranges[static_cast<std::size_t>(i)] = 0.01f * static_cast<float>(i % 3);
  s.ranges[10] = 0.05f;
  SectorDistances d;
  computeSectorDistances(s, {}, d);
  EXPECT_EQ(d.d[3], 0.0);
  EXPECT_EQ(d.d[4], 0.0);
  EXPECT_EQ(d.d[0], 10.0);
  SectorOptions off;
  off.blind_fraction = 2.0;  // the rule disabled: the blinded sectors read free (the former behaviour)
  computeSectorDistances(s, off, d);
  EXPECT_EQ(d.d[3], 10.0);
}

TEST(Sectors, LaserYawAndSectorCount) {
  auto s = frontScan();
  s.vehicle_from_laser = Pose2{1.5, 0.0, 0.2};
  s.ranges[180] = 1.0f;  // laser 0° = vehicle +0.2 rad -> sector index 5 of 12
  SectorOptions o;
  o.sectors = 12;
  SectorDistances d;
  computeSectorDistances(s, o, d);
  EXPECT_EQ(d.count, 12);
  EXPECT_FLOAT_EQ(d.d[static_cast<std::size_t>(SectorDistances::sectorOf(0.2, o))], 1.0f);
  EXPECT_EQ(SectorDistances::sectorOf(0.2, o), 6);
  EXPECT_EQ(SectorDistances::sectorOf(2.0, o), -1);
}

}  // namespace
}  // namespace bisnav
