// Static relief of the avoidance input (navigation/avoidance/static_relief.hpp): returns on mapped
// obstacles count relief_m farther, unmapped returns are unchanged, no map = computeSectorDistances.
#include "navigation/avoidance/static_relief.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <limits>

namespace bisnav {
namespace {

// A 20 m x 20 m map (0.1 m cells) with a mapped wall at x = 5 (map frame).
DistanceField wallAtX5() {
  DistanceField f;
  f.geometry.origin = Vec2(-10.0, -10.0);
  f.geometry.resolution = 0.1;
  f.geometry.width = 200;
  f.geometry.height = 200;
  f.dist.assign(200 * 200, 0.0f);
  for (int r = 0; r < 200; ++r)
    for (int c = 0; c < 200; ++c) f.dist[static_cast<std::size_t>(r * 200 + c)] = static_cast<float>(std::fabs(f.geometry.cellCentre(c, r).x() - 5.0));
  return f;
}

// 181 beams over [-90°, 90°]; beams in (-10°, 10°) see the wall at x = 5 (laser at the origin, R at the
// origin facing +x), one beam at +40° sees an unmapped object at 2 m.
LaserScan scan() {
  LaserScan s;
  s.angle_min = -M_PI / 2;
  s.angle_increment = M_PI / 180.0;
  s.range_min = 0.05f;
  s.range_max = 50.0f;
  s.ranges.assign(181, std::numeric_limits<float>::infinity());
  for (int i = 0; i < 181; ++i) {
    const double a = s.angle(static_cast<std::size_t>(i));
    if (std::fabs(a) < 10.0 * M_PI / 180.0 - 1e-9) s.ranges[static_cast<std::size_t>(i)] = static_cast<float>(5.0 / std::cos(a));
  }
  s.ranges[130] = 2.0f;  // +40°
  return s;
}

TEST(StaticRelief, MappedReturnsAreRelievedUnmappedAreNot) {
  const DistanceField f = wallAtX5();
  const LaserScan sc = scan();
  SectorOptions so;
  SectorDistances raw, rel;
  computeSectorDistances(sc, so, raw);
  StaticReliefOptions ro;
  const StaticReliefStats st = computeRelievedSectorDistances(sc, so, Pose2{}, f, ro, rel);
  EXPECT_EQ(st.returns, 20);  // 19 wall beams + 1 object
  EXPECT_EQ(st.mapped, 19);
  // Sectors 4 and 5 (0-based 3, 4: [-22.5°, 0°), [0°, 22.5°)) see the wall: relieved by relief_m, past
  // the "free" 10 m of the §3 vectors.
  EXPECT_NEAR(raw.d[3], 5.0, 1e-3);
  EXPECT_NEAR(rel.d[3], std::min(raw.d[3] + ro.relief_m, so.max_distance), 1e-6);
  EXPECT_NEAR(rel.d[4], std::min(raw.d[4] + ro.relief_m, so.max_distance), 1e-6);
  EXPECT_GE(ro.guard_m + ro.ramp_m + ro.relief_m, so.max_distance);  // a mapped return past the ramp reads free
  StaticReliefOptions small = ro;
  small.relief_m = 1.5;
  (void)computeRelievedSectorDistances(sc, so, Pose2{}, f, small, rel);
  EXPECT_NEAR(rel.d[3], raw.d[3] + 1.5, 1e-6);
  // Sector 6 ([22.5°, 45°)) holds the unmapped object: unchanged.
  EXPECT_NEAR(raw.d[5], 2.0, 1e-6);
  EXPECT_NEAR(rel.d[5], 2.0, 1e-6);
  // Shift the car 2 m to the left of the map: the wall returns no longer match the map -> raw.
  const StaticReliefStats off = computeRelievedSectorDistances(sc, so, Pose2{-2.0, 0.0, 0.0}, f, ro, rel);
  EXPECT_EQ(off.mapped, 0);
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(rel.d[static_cast<std::size_t>(i)], raw.d[static_cast<std::size_t>(i)]);
  // No map: the same as computeSectorDistances.
  const StaticReliefStats none = computeRelievedSectorDistances(sc, so, Pose2{}, DistanceField{}, ro, rel);
  EXPECT_EQ(none.mapped, 0);
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(rel.d[static_cast<std::size_t>(i)], raw.d[static_cast<std::size_t>(i)]);
}

}  // namespace
}  // namespace bisnav
