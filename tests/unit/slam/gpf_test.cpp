// GPF and EKF-SLAM convergence on synthetic drives (issue 4 tests: "convergence on synthetic drives",
// "relocalisation"), and the tech-notes §5 verification numbers.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "navigation/slam/ekf_slam.hpp"
#include "navigation/slam/gpf.hpp"
#include "navigation/slam/odometry_prediction.hpp"
#include "navigation/slam/slam_metrics.hpp"
#include "tests/unit/slam/synthetic_drive.hpp"

namespace bisnav {
namespace {

struct RunStats {
  double pos_err_max = 0, heading_err_max = 0, map_rms = 0;
  std::size_t mapped = 0, wrong = 0;
};

RunStats run(LandmarkSlam& slam, const std::vector<Vec2>& lms, const std::vector<test::SyntheticStep>& steps,
             const OdometryNoise& noise = OdometryNoise{0.03, 0.015, 0.02, 1e-4, 1e-5}) {
  RunStats r;
  const Pose2 start = steps.front().truth;
  slam.reset(start);
  std::map<int, int> truth_of;  // map id -> true id
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const auto& s = steps[k];
    if (k > 0) slam.predict(s.odom_delta, odometryCovariance(s.odom_delta, noise));
    const SlamUpdateInfo u = slam.update(s.obs);
    for (std::size_t i = 0; i < s.obs.size(); ++i) {
      if (u.assigned[i] < 0) continue;
      auto [it, fresh] = truth_of.emplace(u.assigned[i], s.obs[i].id);
      if (!fresh && it->second != s.obs[i].id) ++r.wrong;
    }
    if (k < 3) continue;  // before the map has 3 confirmed landmarks nothing constrains the pose
    const Pose2 p = slam.pose();
    r.pos_err_max = std::max(r.pos_err_max, (p.translation() - s.truth.translation()).norm());
    r.heading_err_max = std::max(r.heading_err_max, std::abs(angleDiff(p.theta, s.truth.theta)));
  }
  const LandmarkMap m = slam.map();
  std::vector<Vec2> est, tru;
  for (const auto& l : m.landmarks) {
    est.push_back(l.p);
    tru.push_back(lms[static_cast<std::size_t>(truth_of.at(l.id))]);
  }
  r.mapped = m.landmarks.size();
  r.map_rms = alignedRms(est, tru, false);  // map frame = truth frame (reset at the true start)
  return r;
}

TEST(Gpf, ConvergesOnSyntheticLoopWithUnknownIds) {
  const auto lms = test::randomLandmarks(40, 40, 30, 3);
  const auto steps = test::ellipseDrive(lms, 14, 9, 300, 15.0, 0.02, 0.03, 11);
  GeometricProjectionFilter gpf;
  const RunStats r = run(gpf, lms, steps);
  EXPECT_EQ(r.wrong, 0u);
  EXPECT_GE(r.mapped, 30u);
  EXPECT_LT(r.pos_err_max, 0.15);
  EXPECT_LT(r.heading_err_max, rad(2.0));
  EXPECT_LT(r.map_rms, 0.08);
  // The map is the weighted least-squares fit of the filtered constraints (their means are not
  // overwritten): every constraint within a few sigmas of the map geometry (2.8 measured).
  EXPECT_LT(gpf.maxResidual(), 5.0);
}

TEST(Gpf, LiteralStepFourOverwritesTheMeans) {
  // options.overwrite_projected_means: the reconstruction's step 4 as written (kept for comparison).
  const auto lms = test::randomLandmarks(40, 40, 30, 3);
  const auto steps = test::ellipseDrive(lms, 14, 9, 300, 15.0, 0.02, 0.03, 11);
  SlamOptions o;
  o.overwrite_projected_means = true;
  o.sighting_prior = false;
  GeometricProjectionFilter gpf(o);
  const RunStats r = run(gpf, lms, steps);
  EXPECT_EQ(r.wrong, 0u);
  EXPECT_LT(r.map_rms, 0.08);
  EXPECT_LT(gpf.maxResidual(), 1e-3);  // the projected constraints are consistent
}

TEST(Ekf, ConvergesOnSyntheticLoopWithUnknownIds) {
  const auto lms = test::randomLandmarks(40, 40, 30, 3);
  const auto steps = test::ellipseDrive(lms, 14, 9, 300, 15.0, 0.02, 0.03, 11);
  EkfSlam ekf;
  const RunStats r = run(ekf, lms, steps);
  EXPECT_EQ(r.wrong, 0u);
  EXPECT_GE(r.mapped, 30u);
  EXPECT_LT(r.pos_err_max, 0.15);
  EXPECT_LT(r.map_rms, 0.08);
}

// tech-notes §5 verification: 8 landmarks, 12 poses, shuffled observations, sigma 3 cm:
// every association correct, pose error <= 0.07 m / 0.008 rad in the python reference.
TEST(Gpf, TechNotesScenarioEightLandmarks) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-8, 14), uy(-8, 8);
  std::vector<Vec2> lms;
  for (int i = 0; i < 8; ++i) lms.emplace_back(ux(rng), uy(rng));
  std::normal_distribution<double> n(0, 0.03);
  GeometricProjectionFilter gpf;
  gpf.reset({});
  SlamOptions o;
  std::map<int, int> truth_of;
  int wrong = 0;
  double err_max = 0, th_max = 0;
  Pose2 prev;
  for (int t = 0; t < 12; ++t) {
    const Pose2 P{0.8 * t, 1.5 * std::sin(0.15 * t), 0.2 * std::cos(0.15 * t)};
    const Pose2 P0{0, 0, 0.2};
    const Pose2 truth = P0.inverse() * P;  // map frame = robot frame at the first pose
    if (t > 0) {
      const Pose2 d = prev.inverse() * truth;
      gpf.predict(d, odometryCovariance(d, OdometryNoise{0.3, 0.1, 0.1, 1e-3, 1e-3}));  // a poor prior
    }
    prev = truth;
    std::vector<LandmarkObservation> obs;
    for (int q = 0; q < 8; ++q) {
      const Vec2 z = P.inverse() * lms[static_cast<std::size_t>(q)] + Vec2(n(rng), n(rng));
      if (z.norm() < 14.0) obs.push_back({z, Eigen::Matrix2d::Identity() * 9e-4, q});
    }
    std::shuffle(obs.begin(), obs.end(), rng);
    const auto u = gpf.update(obs);
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (u.assigned[i] < 0) continue;
      auto [it, fresh] = truth_of.emplace(u.assigned[i], obs[i].id);
      wrong += (!fresh && it->second != obs[i].id) ? 1 : 0;
    }
    err_max = std::max(err_max, (gpf.pose().translation() - truth.translation()).norm());
    th_max = std::max(th_max, std::abs(angleDiff(gpf.pose().theta, truth.theta)));
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_LT(err_max, 0.10);
  EXPECT_LT(th_max, 0.015);
}

// Regression (carpark_slam_mapping diverged): a loop whose landmarks are only near the corners, so
// the car drives long stretches with 0-3 reflectors in view (1-2 most of the time). Two laps:
// re-entering a corner must associate with
// the landmarks mapped on the first lap (no duplicates, no wrong match) and the pose must stay
// within the car-park targets' order of magnitude.
TEST(Slam, SparseCornerLoopConvergesWithoutDuplicates) {
  const double w = 40, h = 24, r = 4;
  std::vector<Vec2> lms;
  for (const Vec2& c : {Vec2(0, 0), Vec2(w, 0), Vec2(w, h), Vec2(0, h)}) {
    const Vec2 in = (Vec2(w / 2, h / 2) - c).normalized();
    const Vec2 base = c - 2.5 * in, tx(in.x() > 0 ? 5 : -5, 0), ty(0, in.y() > 0 ? 5 : -5);
    lms.push_back(base);
    lms.push_back(base + tx);
    lms.push_back(base + ty);
  }
  lms.emplace_back(w / 2, -3);  // one on the first side: a single landmark in view for a while
  const auto steps = test::rectangleDrive(lms, w, h, r, 2, 0.14, 15.0, 0.01, 0.0, 5);
  for (const SlamFilterType type : {SlamFilterType::kGpf, SlamFilterType::kEkf}) {
    auto slam = makeLandmarkSlam(type);
    const RunStats st = run(*slam, lms, steps, OdometryNoise{});
    SCOPED_TRACE(slam->name());
    EXPECT_EQ(st.wrong, 0u);
    EXPECT_EQ(st.mapped, lms.size());  // every landmark once: loop closures were associated
    EXPECT_LT(st.pos_err_max, 0.40);  // GPF 0.32 m measured: first-lap drift kept in the map
    EXPECT_LT(st.heading_err_max, rad(2.0));
    EXPECT_LT(st.map_rms, 0.20);  // the GPF keeps the first lap's exploration drift in its map
  }
}

// Two reflectors in view and a poor pose prior that admits the swapped assignment as well: the
// 2-clique is ambiguous (no orientation test exists for two points), so the filter must not move
// the pose onto the swapped solution; it keeps the odometry prediction.
TEST(Gpf, TwoLandmarksAmbiguousSwapDoesNotMoveThePose) {
  LandmarkMap map;
  map.landmarks.push_back({0, Vec2(10, 1.0), Eigen::Matrix2d::Identity() * 1e-4, 10});
  map.landmarks.push_back({1, Vec2(10, -1.0), Eigen::Matrix2d::Identity() * 1e-4, 10});
  for (const SlamFilterType type : {SlamFilterType::kGpf, SlamFilterType::kEkf}) {
    auto slam = makeLandmarkSlam(type);
    slam->reset({});
    slam->loadMap(map);
    slam->setMode(SlamMode::kLocalisation);
    // Predicted pose is right but very uncertain in heading (pi rotation about the midpoint of the
    // two landmarks would swap them and is inside the gate).
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    P.diagonal() << 4.0, 4.0, 4.0;
    slam->setPose(Pose2{0.0, 0.0, 0.0}, P);
    const Pose2 truth{0.2, 0.1, 0.0};
    std::vector<LandmarkObservation> obs;
    for (const auto& l : map.landmarks) obs.push_back({truth.inverse() * l.p, Eigen::Matrix2d::Identity() * 1e-4, -1});
    const SlamUpdateInfo u = slam->update(obs);
    SCOPED_TRACE(slam->name());
    const Pose2 p = slam->pose();
    if (u.matched > 0) {
      for (std::size_t i = 0; i < obs.size(); ++i) {
        if (u.assigned[i] >= 0) {
          EXPECT_EQ(u.assigned[i], static_cast<int>(i));
        }
      }
      EXPECT_LT((p.translation() - truth.translation()).norm(), 0.05);
    } else {
      EXPECT_LT(p.translation().norm(), 1e-9);  // unchanged: trust the prediction
    }
    EXPECT_LT(std::abs(angleDiff(p.theta, 0.0)), 0.1);  // never the swapped (pi) solution
  }
}

TEST(Slam, LocalisationModeFreezesMapAndRelocalises) {
  const auto lms = test::randomLandmarks(40, 40, 30, 5);
  const auto steps = test::ellipseDrive(lms, 14, 9, 240, 15.0, 0.02, 0.03, 12);
  for (auto type : {SlamFilterType::kGpf, SlamFilterType::kEkf}) {
    auto slam = makeLandmarkSlam(type);
    run(*slam, lms, steps);
    const LandmarkMap before = slam->map();
    ASSERT_GE(before.landmarks.size(), 20u);
    slam->setMode(SlamMode::kLocalisation);
    // Kidnap: pose far off, then relocalise from one scan in the middle of the drive.
    slam->setPose({50, 50, 1.0}, Eigen::Matrix3d::Identity());
    const auto& s = steps[100];
    const auto r = slam->relocalise(s.obs);
    ASSERT_TRUE(r.ok()) << slam->name() << ": " << r.error().toString();
    EXPECT_LT((r->map_from_vehicle.translation() - s.truth.translation()).norm(), 0.1) << slam->name();
    EXPECT_LT(std::abs(angleDiff(r->map_from_vehicle.theta, s.truth.theta)), 0.02) << slam->name();
    EXPECT_GT(r->quality, 0.5);
    EXPECT_FALSE(r->ambiguous);
    // Tracking continues in localisation mode; the map does not change.
    for (std::size_t k = 101; k < 140; ++k) {
      slam->predict(steps[k].odom_delta, odometryCovariance(steps[k].odom_delta, OdometryNoise{}));
      const auto u = slam->update(steps[k].obs);
      EXPECT_EQ(u.added, 0);
    }
    EXPECT_LT((slam->pose().translation() - steps[139].truth.translation()).norm(), 0.1) << slam->name();
    const LandmarkMap after = slam->map();
    ASSERT_EQ(after.landmarks.size(), before.landmarks.size());
    for (std::size_t i = 0; i < after.landmarks.size(); ++i)
      EXPECT_EQ(after.landmarks[i].p, before.landmarks[i].p) << slam->name();
  }
}

// The execution and server engineers localise on a SAVED map: a fresh filter, loadMap(), global
// relocalisation from one scan, then tracking in localisation mode over the rest of the drive.
// loadMap() also rebuilds the pair/triplet constraints, so mapping can continue on the loaded map.
TEST(Gpf, RelocalisesAndTracksOnALoadedMap) {
  const auto lms = test::randomLandmarks(40, 40, 30, 5);
  const auto steps = test::ellipseDrive(lms, 14, 9, 240, 15.0, 0.02, 0.03, 12);
  GeometricProjectionFilter mapper;
  run(mapper, lms, steps);
  const LandmarkMap saved = mapper.map();
  ASSERT_GE(saved.landmarks.size(), 20u);

  GeometricProjectionFilter loc;
  loc.reset({-40, 30, 2.0});  // an arbitrary, wrong pose
  loc.loadMap(saved);
  EXPECT_GT(loc.pairCount(), saved.landmarks.size());
  EXPECT_GT(loc.tripletCount(), 0u);
  EXPECT_LT(loc.maxResidual(), 1e-6);  // the rebuilt constraints are the map geometry
  loc.setMode(SlamMode::kLocalisation);
  const std::size_t k0 = 60;
  const auto r = loc.relocalise(steps[k0].obs);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_LT((r->map_from_vehicle.translation() - steps[k0].truth.translation()).norm(), 0.1);
  EXPECT_GT(r->quality, 0.5);
  double err_max = 0, th_max = 0, q_sum = 0;
  int q_n = 0;
  for (std::size_t k = k0 + 1; k < steps.size(); ++k) {
    loc.predict(steps[k].odom_delta, odometryCovariance(steps[k].odom_delta, OdometryNoise{}));
    const auto u = loc.update(steps[k].obs);
    EXPECT_EQ(u.added, 0);
    if (!steps[k].obs.empty()) {
      q_sum += u.quality;
      ++q_n;
    }
    err_max = std::max(err_max, (loc.pose().translation() - steps[k].truth.translation()).norm());
    th_max = std::max(th_max, std::abs(angleDiff(loc.pose().theta, steps[k].truth.theta)));
  }
  EXPECT_LT(err_max, 0.10);
  EXPECT_LT(th_max, rad(2.0));
  EXPECT_GT(q_sum / std::max(1, q_n), 0.6) << "mean tracking quality";
  EXPECT_EQ(loc.map().landmarks.size(), saved.landmarks.size());

  // Mapping mode on the loaded map: a second lap keeps the map (no duplicates, small change).
  GeometricProjectionFilter again;
  again.reset(steps.front().truth);
  again.loadMap(saved);
  for (std::size_t k = 1; k < steps.size(); ++k) {
    again.predict(steps[k].odom_delta, odometryCovariance(steps[k].odom_delta, OdometryNoise{}));
    again.update(steps[k].obs);
  }
  const LandmarkMap m2 = again.map();
  EXPECT_LE(m2.landmarks.size(), saved.landmarks.size() + 2);
  double moved_max = 0;
  for (const auto& l : saved.landmarks)
    if (const MapLandmark* l2 = m2.find(l.id)) moved_max = std::max(moved_max, (l2->p - l.p).norm());
  EXPECT_LT(moved_max, 0.10);
}

TEST(Slam, RelocalisationRefusesTooFewLandmarks) {
  GeometricProjectionFilter gpf;
  LandmarkMap m;
  for (int i = 0; i < 10; ++i) m.landmarks.push_back({i, Vec2(i * 1.7, (i * i) % 7 * 1.3), Eigen::Matrix2d::Identity() * 1e-4, 5});
  gpf.loadMap(m);
  std::vector<LandmarkObservation> obs{{Vec2(1, 1), Eigen::Matrix2d::Identity() * 4e-4, -1},
                                       {Vec2(3, 1), Eigen::Matrix2d::Identity() * 4e-4, -1}};
  const auto r = gpf.relocalise(obs);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kNotFound);
}

TEST(Gpf, SpuriousLandmarksArePruned) {
  const auto lms = test::randomLandmarks(30, 40, 30, 8);
  auto steps = test::ellipseDrive(lms, 14, 9, 200, 15.0, 0.02, 0.03, 13);
  // A ghost seen once in the middle of the drive (e.g. a bright jacket).
  steps[50].obs.push_back({Vec2(4.0, 0.3), Eigen::Matrix2d::Identity() * 4e-4, 999});
  GeometricProjectionFilter gpf;
  gpf.reset(steps.front().truth);
  int pruned = 0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    if (k > 0) gpf.predict(steps[k].odom_delta, odometryCovariance(steps[k].odom_delta, OdometryNoise{}));
    pruned += gpf.update(steps[k].obs).pruned;
  }
  EXPECT_GE(pruned, 1);
  const Vec2 ghost = steps[50].truth * Vec2(4.0, 0.3);
  for (const auto& l : gpf.map().landmarks) EXPECT_GT((l.p - ghost).norm(), 0.3);
}

}  // namespace
}  // namespace bisnav
