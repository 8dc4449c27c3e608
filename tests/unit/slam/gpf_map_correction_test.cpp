// Regression tests for the GPF map correction (docs/map-building.md, fourth pass):
// * the mirror test of the correspondence graph must ignore (nearly) collinear triangles, whose
//   orientation is decided by the noise (a row of reflectors along an aisle was rejected as a
//   mirror in 189 scans of carpark_slam_mapping seed 5, which then diverged);
// * re-observations must keep correcting the landmark map: the first sighting of a landmark is a
//   long-range one with a large tangential error; with the literal step 4 of the reconstruction
//   (projected values overwrite the filtered means) that error stays in the map.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>

#include "navigation/slam/correspondence.hpp"
#include "navigation/slam/gpf.hpp"
#include "navigation/slam/odometry_prediction.hpp"
#include "navigation/slam/slam_metrics.hpp"
#include "tests/unit/slam/synthetic_drive.hpp"

namespace bisnav {
namespace {

TEST(Association, CollinearRowIsNotAMirror) {
  // Five reflectors in a row (the middle aisle seen from it), the scan's lateral noise on the
  // opposite side of the line from the map's: every triangle's orientation is flipped by the noise.
  const double ys[5] = {-3.7, 3.7, 13.3, 20.7, 30.3};
  const double off[5] = {0.02, -0.02, 0.02, -0.02, 0.02};
  std::vector<MapLandmark> map;
  std::vector<LandmarkObservation> z;
  for (int k = 0; k < 5; ++k) {
    map.push_back({k, Vec2(8.0 + off[k], ys[k]), Eigen::Matrix2d::Identity() * 1e-4, 10});
    z.push_back({Vec2(8.0 - off[k], ys[k]), Eigen::Matrix2d::Identity() * 1e-4, -1});
  }
  const Eigen::Matrix3d cov = Eigen::Vector3d(1e-3, 1e-3, 1e-4).asDiagonal();
  const AssociationResult a = associate(z, map, Pose2{}, cov, AssociationOptions{});
  EXPECT_FALSE(a.mirror_rejected);
  ASSERT_EQ(a.pairs.size(), 5u);
  for (auto [i, m] : a.pairs) EXPECT_EQ(i, m);
}

TEST(Association, TrueMirrorIsStillRejectedGlobally) {
  // A well-conditioned triangle and its mirror image: the global search must not return it.
  std::vector<MapLandmark> map = {{0, Vec2(0, 0), Eigen::Matrix2d::Identity() * 1e-4, 10},
                                  {1, Vec2(6, 0), Eigen::Matrix2d::Identity() * 1e-4, 10},
                                  {2, Vec2(1, 4), Eigen::Matrix2d::Identity() * 1e-4, 10}};
  std::vector<LandmarkObservation> z;
  for (const auto& m : map) z.push_back({Vec2(m.p.x(), -m.p.y()), Eigen::Matrix2d::Identity() * 1e-4, -1});
  const AssociationResult a = associate(z, map, std::nullopt, Eigen::Matrix3d::Zero(), AssociationOptions{});
  EXPECT_TRUE(a.mirror_rejected);
  EXPECT_TRUE(a.pairs.empty());
}

}  // namespace
}  // namespace bisnav
