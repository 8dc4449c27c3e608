// Moving-obstacle tracks (alpha-beta, constant velocity) and the time-to-collision shortening of sectors.
#include "navigation/perception/tracks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tests/unit/test_scans.hpp"

namespace bisnav {
namespace {

using test::scanWithDisc;

TEST(Tracks, EstimatesTheVelocityOfAWalker) {
  MovingObstacleTracker tr;
  const Vec2 v(0.0, -1.2);  // crossing from the left at 1.2 m/s
  for (int k = 0; k < 30; ++k) tr.update(scanWithDisc(Vec2(4.0, 3.0) + v * (k * 0.1), k * 0.1), Pose2{});
  ASSERT_EQ(tr.trackCount(), 1);
  const auto& t = tr.track(0);
  EXPECT_TRUE(tr.isMoving(t));
  EXPECT_NEAR(t.velocity.x(), 0.0, 0.1);
  EXPECT_NEAR(t.velocity.y(), -1.2, 0.1);
}

TEST(Tracks, StaticPostIsNotMovingAndWallIsNotTracked) {
  MovingObstacleTracker tr;
  for (int k = 0; k < 20; ++k) {
    auto s = scanWithDisc(Vec2(3.0, 0.5), k * 0.1);
    for (std::size_t i = 0; i < 120; ++i) s.ranges[i] = static_cast<float>(2.0 / std::cos(s.angle(i) + M_PI / 2 - 0.3));  // wall
    tr.update(s, Pose2{});
  }
  int moving = 0;
  for (int i = 0; i < tr.trackCount(); ++i) moving += tr.isMoving(tr.track(i)) ? 1 : 0;
  EXPECT_EQ(moving, 0);
  EXPECT_LE(tr.trackCount(), 1);
}

TEST(Tracks, ClosingPedestrianShortensItsSectorAndPredictionCanBeSwitchedOff) {
  TrackerOptions o;
  MovingObstacleTracker tr(o);
  const Vec2 v(-1.0, 0.0);  // walking straight at the car
  for (int k = 0; k < 20; ++k) tr.update(scanWithDisc(Vec2(6.0, 0.3) + v * (k * 0.1), k * 0.1), Pose2{});
  const Vec2 now = Vec2(6.0, 0.3) + v * 1.9;
  SectorOptions so;
  SectorDistances d;
  computeSectorDistances(scanWithDisc(now, 2.0), so, d);
  const int i = SectorDistances::sectorOf(std::atan2(now.y(), now.x()), so);
  const double before = d.d[static_cast<std::size_t>(i)];
  const auto sum = tr.shortenSectors(d, so, Pose2{}, Pose2{});
  EXPECT_EQ(sum.moving_tracks, 1);
  EXPECT_NEAR(sum.min_ttc_s, now.norm() / 1.0, 0.6);
  EXPECT_LT(d.d[static_cast<std::size_t>(i)], before - 1.0);  // ~1.5 m shorter (1 m/s x 1.5 s)
  // Off: unchanged.
  tr.setPredict(false);
  SectorDistances d2;
  computeSectorDistances(scanWithDisc(now, 2.0), so, d2);
  const auto off = tr.shortenSectors(d2, so, Pose2{}, Pose2{});
  EXPECT_EQ(off.shortened, 0);
  EXPECT_EQ(d2.d[static_cast<std::size_t>(i)], before);
}

// A pedestrian walking towards the car 1.2 m to the left of the laser passes beside it: the sectors he
// will cross get the ranges he will be at (>= 1.2 m), the one straight ahead-left where he is now is not
// shortened (the former radial rule |p| - c min(horizon, ttc) made it 1.5 m: citr_front stood for minutes
// next to a stream of passers-by).
TEST(Tracks, PasserByShortensOnlyTheSectorsHeWillCrossToHisRangeThere) {
  MovingObstacleTracker tr;
  const Vec2 v(-1.1, 0.0);
  const Vec2 p0(5.2, 1.2);
  for (int k = 0; k <= 20; ++k) tr.update(scanWithDisc(p0 + v * (k * 0.1), k * 0.1), Pose2{});
  const Vec2 now = p0 + v * 2.0;  // (3.0, 1.2): bearing 21.8 deg, sector 4 (0..22.5 deg)
  SectorOptions so;
  SectorDistances d;
  computeSectorDistances(scanWithDisc(now, 2.0), so, d);
  ASSERT_EQ(SectorDistances::sectorOf(std::atan2(now.y(), now.x()), so), 4);
  const SectorDistances before = d;
  tr.shortenSectors(d, so, Pose2{}, Pose2{});
  EXPECT_GE(d.d[4], before.d[4] - 1e-9);  // where he is: not shortened (the radial rule gave 1.49 m)
  EXPECT_GT(d.d[4], 2.7);
  // Where he will be within the 1.5 s horizon: about (1.35, 1.2) at 41.6 deg, sector 5, 1.8 m (the track
  // is the visible arc's centroid, 0.1-0.2 m nearer than the centre).
  EXPECT_LT(d.d[5], before.d[5]);
  EXPECT_GT(d.d[5], 1.3);
  EXPECT_LT(d.d[5], 1.95);
  for (int i : {0, 1, 2, 3, 6, 7}) EXPECT_EQ(d.d[static_cast<std::size_t>(i)], before.d[static_cast<std::size_t>(i)]) << i;
}

// Heading at the laser (0.2 m to its left) and reaching it within the horizon: his own sector reads where
// he will be in ~0.75 s, the sectors he then crosses beside the laser less than 0.3 m.
TEST(Tracks, PedestrianReachingTheLaserWithinTheHorizonReadsMinDistance) {
  TrackerOptions o;
  MovingObstacleTracker tr(o);
  const Vec2 v(-1.2, 0.0);
  const Vec2 p0(4.0, 0.2);
  for (int k = 0; k <= 20; ++k) tr.update(scanWithDisc(p0 + v * (k * 0.1), k * 0.1), Pose2{});
  const Vec2 now = p0 + v * 2.0;  // (1.6, 0.2), 1.3 s from the laser
  SectorOptions so;
  SectorDistances d;
  computeSectorDistances(scanWithDisc(now, 2.0), so, d);
  tr.shortenSectors(d, so, Pose2{}, Pose2{});
  const int i = SectorDistances::sectorOf(std::atan2(now.y(), now.x()), so);
  EXPECT_LE(d.d[static_cast<std::size_t>(i)], 0.8);
  double nearest = 1e9;
  for (int k = 0; k < d.count; ++k) nearest = std::min(nearest, d.d[static_cast<std::size_t>(k)]);
  EXPECT_LE(nearest, 0.3);
}

TEST(Tracks, CrossingPedestrianAppearsInTheFrontSector) {
  MovingObstacleTracker tr;
  const Vec2 v(0.0, -1.3);
  for (int k = 0; k < 15; ++k) tr.update(scanWithDisc(Vec2(2.5, 3.5) + v * (k * 0.1), k * 0.1), Pose2{});
  SectorOptions so;
  SectorDistances d;
  computeSectorDistances(scanWithDisc(Vec2(2.5, 3.5) + v * 1.4, 1.4), so, d);
  const double front_before = d.d[3];
  tr.shortenSectors(d, so, Pose2{}, Pose2{});
  // In 1.5 s the pedestrian is at (2.5, -0.3): front-right sector (index 3).
  EXPECT_LT(d.d[3], front_before);
  EXPECT_LT(d.d[3], 3.0);
}

}  // namespace
}  // namespace bisnav
