// Regression tests for the GPF map correction (docs/map-building.md, fourth pass):
// * the mirror test of the correspondence graph must ignore (nearly) collinear triangles, whose
//   orientation is decided by the noise (a row of reflectors along an aisle was rejected as a
//   mirror in 189 scans of carpark_slam_mapping seed 5, which then diverged);
// * re-observations must keep correcting the landmark map: the first sighting of a landmark is a
//   long-range one with a large tangential error; with the literal step 4 of the reconstruction
//   (projected values overwrite the filtered means) that error stays in the map.
#include <gtest/gtest.h>

#include <algorithm>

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

namespace bisnav {
namespace {

// A corridor driven once: reflectors on both sides every 6 m, seen up to 30 m ahead with a
// tangential error that grows with the range (1 cm per m, as the single-beam reflectors of the
// extractor at long range), so a landmark's FIRST sighting (at ~30 m) is its worst. Returns the
// map RMS against the truth (map frame = truth frame).
double corridorMapRms(const SlamOptions& o, double* pos_err_max) {
  std::vector<Vec2> lms;
  for (double x = 3; x < 120; x += 6) {
    lms.emplace_back(x, 4.0);
    lms.emplace_back(x + 3, -4.0);
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  GeometricProjectionFilter gpf(o);
  gpf.reset(Pose2{});
  Pose2 truth;
  const OdometryNoise noise{};
  std::map<int, int> truth_of;
  *pos_err_max = 0.0;
  for (int k = 0; k < 700; ++k) {
    if (k > 0) {
      const Pose2 d{0.14, 0.0, 0.0};
      truth = truth * d;
      const Pose2 dn{d.x + 0.002 * n01(rng), 0.001 * n01(rng), 0.0005 * n01(rng)};
      gpf.predict(dn, odometryCovariance(dn, noise));
    }
    std::vector<LandmarkObservation> z;
    for (std::size_t q = 0; q < lms.size(); ++q) {
      const Vec2 v = truth.inverse() * lms[q];
      const double r = v.norm();
      if (v.x() < 0 || r > 30.0) continue;
      const Vec2 radial = v / r, tangential(-radial.y(), radial.x());
      const double st = 0.01 * r + 0.005, sr = 0.01;
      LandmarkObservation o2;
      o2.p = v + sr * n01(rng) * radial + st * n01(rng) * tangential;
      o2.cov = sr * sr * radial * radial.transpose() + st * st * tangential * tangential.transpose();
      o2.id = static_cast<int>(q);
      z.push_back(o2);
    }
    std::shuffle(z.begin(), z.end(), rng);
    const SlamUpdateInfo u = gpf.update(z);
    for (std::size_t i = 0; i < z.size(); ++i)
      if (u.assigned[i] >= 0) truth_of.emplace(u.assigned[i], z[i].id);
    *pos_err_max = std::max(*pos_err_max, (gpf.pose().translation() - truth.translation()).norm());
  }
  std::vector<Vec2> est, tru;
  for (const auto& l : gpf.map().landmarks) {
    est.push_back(l.p);
    tru.push_back(lms[static_cast<std::size_t>(truth_of.at(l.id))]);
  }
  return alignedRms(est, tru, false);
}

TEST(Gpf, ReobservationCorrectsALongRangeFirstSighting) {
  double pos_new = 0.0, pos_old = 0.0;
  const double rms_new = corridorMapRms(SlamOptions{}, &pos_new);
  SlamOptions old;
  old.overwrite_projected_means = true;  // the behaviour before the fourth pass
  old.sighting_prior = false;
  const double rms_old = corridorMapRms(old, &pos_old);
  std::printf("corridor map rms: %.4f m (old %.4f m), pos err max %.3f m (old %.3f m)\n", rms_new, rms_old, pos_new,
              pos_old);
  SlamOptions no_prior;
  no_prior.sighting_prior = false;
  double pos_np = 0.0;
  const double rms_np = corridorMapRms(no_prior, &pos_np);
  std::printf("without the sighting prior: map rms %.4f m, pos err max %.3f m\n", rms_np, pos_np);
  EXPECT_LT(rms_new, 0.10);
  EXPECT_LT(pos_new, 0.15);
  EXPECT_LT(rms_new, 0.5 * rms_old);
}

}  // namespace
}  // namespace bisnav
