// Regression test for the GPF constraint measurement variance (docs/map-building.md, session 5).
// A distance or angle measured in one scan between two far reflectors is as uncertain as their
// tangential errors across the pair: a single-beam reflector at range r has a tangential sigma of
// about r x half the beam spacing but a radial sigma of 1 cm. The former isotropic 0.5 trace(C) per
// landmark halved that tangential variance, so far first sightings were trusted too much by the
// scalar filters, and on a long exploration drive with 1-3 reflectors in view that error went into
// the map and, through the pose fit, into the pose (carpark_slam_mapping seed 2: 0.155 m, 8.8 cm).
// Here: 1000 scans along 135 m, at most 5 reflectors in view, most of them far.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "navigation/slam/gpf.hpp"
#include "navigation/slam/odometry_prediction.hpp"
#include "navigation/slam/slam_metrics.hpp"

namespace bisnav {
namespace {

struct Drive {
  double map_rms = 0.0;
  double pos_err_max = 0.0;
  double max_in_view = 0.0;
};

// An exploration corridor driven once (no loop closure): reflectors alternately left and right,
// `spacing_m` apart, seen up to 45 m ahead by a 0.5 deg laser (tangential sigma = range x half the
// beam spacing, radial 1 cm, as the extractor's centreCovariance), odometry with small noise.
Drive corridor(const SlamOptions& o, unsigned seed, double spacing_m) {
  std::vector<Vec2> lms;
  bool left = true;
  for (double x = 4; x < 160; x += spacing_m, left = !left) lms.emplace_back(x, left ? 3.5 : -3.5);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  GeometricProjectionFilter gpf(o);
  gpf.reset(Pose2{});
  Pose2 truth;
  const OdometryNoise noise{};
  std::map<int, int> truth_of;
  Drive out;
  const double half_beam = 0.5 * 0.5 * 3.14159265358979 / 180.0;
  for (int k = 0; k < 1000; ++k) {
    if (k > 0) {
      const Pose2 d{0.135, 0.0, 0.0};
      truth = truth * d;
      const Pose2 dn{d.x + 0.002 * n01(rng), 0.001 * n01(rng), 0.0004 * n01(rng)};
      gpf.predict(dn, odometryCovariance(dn, noise));
    }
    std::vector<LandmarkObservation> z;
    for (std::size_t q = 0; q < lms.size(); ++q) {
      const Vec2 v = truth.inverse() * lms[q];
      const double r = v.norm();
      if (v.x() < 0.5 || r > 45.0) continue;
      const Vec2 radial = v / r, tangential(-radial.y(), radial.x());
      const double st = std::max(r * half_beam, 0.005), sr = 0.01;
      LandmarkObservation ob;
      ob.p = v + sr * n01(rng) * radial + st * n01(rng) * tangential;
      ob.cov = sr * sr * radial * radial.transpose() + st * st * tangential * tangential.transpose();
      ob.id = static_cast<int>(q);
      z.push_back(ob);
    }
    out.max_in_view = std::max(out.max_in_view, static_cast<double>(z.size()));
    std::shuffle(z.begin(), z.end(), rng);
    const SlamUpdateInfo u = gpf.update(z);
    for (std::size_t i = 0; i < z.size(); ++i)
      if (u.assigned[i] >= 0) truth_of.emplace(u.assigned[i], z[i].id);
    out.pos_err_max = std::max(out.pos_err_max, (gpf.pose().translation() - truth.translation()).norm());
  }
  std::vector<Vec2> est, tru;
  for (const auto& l : gpf.map().landmarks) {
    est.push_back(l.p);
    tru.push_back(lms[static_cast<std::size_t>(truth_of.at(l.id))]);
  }
  double ss = 0.0;  // map frame = truth frame (the drive starts at the known origin): no alignment
  for (std::size_t i = 0; i < est.size(); ++i) ss += (est[i] - tru[i]).squaredNorm();
  out.map_rms = est.empty() ? 1e9 : std::sqrt(ss / static_cast<double>(est.size()));
  return out;
}

TEST(Gpf, FarReflectorsTangentialErrorIsWeightedAcrossThePair) {
  SlamOptions isotropic;
  isotropic.directional_variance = false;  // the behaviour before session 5
  double sum_new = 0.0, sum_old = 0.0, pos_new = 0.0, pos_old = 0.0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Drive a = corridor(SlamOptions{}, seed, 10.0);
    const Drive b = corridor(isotropic, seed, 10.0);
    std::printf("seed %u: map rms %.4f m (isotropic %.4f m), pos err max %.3f m (%.3f m), <= %.0f in view\n", seed,
                a.map_rms, b.map_rms, a.pos_err_max, b.pos_err_max, a.max_in_view);
    sum_new += a.map_rms;
    sum_old += b.map_rms;
    pos_new = std::max(pos_new, a.pos_err_max);
    pos_old = std::max(pos_old, b.pos_err_max);
  }
  std::printf("mean map rms %.4f m (isotropic %.4f m), pos err max %.3f m (%.3f m)\n", sum_new / 4, sum_old / 4,
              pos_new, pos_old);
  EXPECT_LT(sum_new, 0.8 * sum_old);
}

}  // namespace
}  // namespace bisnav
