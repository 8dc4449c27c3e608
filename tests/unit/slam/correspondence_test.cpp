// Correspondence-graph association: clutter, occlusion and mirror configurations (issue 4 tests;
// tech-notes §5 robustness numbers: 10 map landmarks, 2 occluded, 3 clutter -> clique 8/8).
#include <gtest/gtest.h>

#include <random>

#include "navigation/slam/correspondence.hpp"
#include "navigation/slam/rigid_fit.hpp"

namespace bisnav {
namespace {

std::vector<MapLandmark> mapOf(const std::vector<Vec2>& pts) {
  std::vector<MapLandmark> m;
  for (std::size_t i = 0; i < pts.size(); ++i)
    m.push_back({static_cast<int>(i), pts[i], Eigen::Matrix2d::Identity() * 1e-4, 10});
  return m;
}

std::vector<LandmarkObservation> observe(const std::vector<Vec2>& pts, const Pose2& pose, double sigma,
                                         std::mt19937& rng) {
  std::normal_distribution<double> n(0, sigma);
  std::vector<LandmarkObservation> z;
  for (std::size_t i = 0; i < pts.size(); ++i)
    z.push_back({pose.inverse() * pts[i] + Vec2(n(rng), n(rng)), Eigen::Matrix2d::Identity() * sigma * sigma,
                 static_cast<int>(i)});
  return z;
}

TEST(MaximumClique, FindsTheLargestClique) {
  // Two triangles {0,1,2}, {3,4,5} and a 4-clique {5,6,7,8}.
  std::vector<std::vector<int>> adj(9);
  auto edge = [&](int a, int b) {
    adj[static_cast<std::size_t>(a)].push_back(b);
    adj[static_cast<std::size_t>(b)].push_back(a);
  };
  edge(0, 1); edge(1, 2); edge(0, 2); edge(3, 4); edge(4, 5); edge(3, 5);
  for (int a = 5; a <= 8; ++a)
    for (int b = a + 1; b <= 8; ++b) edge(a, b);
  EXPECT_EQ(maximumClique(adj, 10000), (std::vector<int>{5, 6, 7, 8}));
}

TEST(Association, ClutterAndOcclusionTechNotesCase) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-8, 14), uy(-8, 8);
  std::vector<Vec2> lm;
  for (int i = 0; i < 10; ++i) lm.emplace_back(ux(rng), uy(rng));
  const Pose2 truth{1.3, -0.7, 0.6};
  auto z = observe(lm, truth, 0.03, rng);
  z.erase(z.begin() + 7, z.begin() + 9);  // occlude two
  std::uniform_real_distribution<double> uc(-6, 6);
  for (int c = 0; c < 3; ++c) z.push_back({Vec2(uc(rng), uc(rng)), Eigen::Matrix2d::Identity() * 9e-4, -1});
  AssociationOptions opt;
  const auto a = associate(z, mapOf(lm), std::nullopt, Eigen::Matrix3d::Zero(), opt);
  ASSERT_EQ(a.pairs.size(), 8u);
  std::vector<Vec2> zs, xs;
  for (auto [i, m] : a.pairs) {
    EXPECT_EQ(z[static_cast<std::size_t>(i)].id, m) << "observation " << i;
    zs.push_back(z[static_cast<std::size_t>(i)].p);
    xs.push_back(lm[static_cast<std::size_t>(m)]);
  }
  const Pose2 p = procrustes(zs, xs);
  EXPECT_NEAR(p.x, truth.x, 0.05);
  EXPECT_NEAR(p.y, truth.y, 0.05);
  EXPECT_NEAR(p.theta, truth.theta, 0.01);
}

TEST(Association, HeavyClutterWithPredictedPose) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-15, 15);
  std::vector<Vec2> lm;
  for (int i = 0; i < 40; ++i) lm.emplace_back(ux(rng), ux(rng));
  const Pose2 truth{2.0, 1.0, -0.3};
  auto z = observe(lm, truth, 0.02, rng);
  for (int c = 0; c < 20; ++c) z.push_back({Vec2(ux(rng), ux(rng)), Eigen::Matrix2d::Identity() * 4e-4, -1});
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  P.diagonal() << 0.04, 0.04, 0.001;
  const Pose2 predicted{2.15, 0.9, -0.32};
  const auto a = associate(z, mapOf(lm), predicted, P, AssociationOptions{});
  EXPECT_GE(a.pairs.size(), 38u);
  for (auto [i, m] : a.pairs) EXPECT_EQ(z[static_cast<std::size_t>(i)].id, m);
}

// An isosceles triangle plus its mirror image: distances alone cannot tell them apart.
TEST(Association, MirrorImageIsRejected) {
  const std::vector<Vec2> lm{{0, 0}, {4, 0}, {1, 3}};  // scalene
  // Observations are the mirror image (y -> -y): every pairwise distance matches.
  std::vector<LandmarkObservation> z;
  for (const auto& p : lm) z.push_back({Vec2(p.x(), -p.y()), Eigen::Matrix2d::Identity() * 1e-4, -1});
  const auto a = associate(z, mapOf(lm), std::nullopt, Eigen::Matrix3d::Zero(), AssociationOptions{});
  EXPECT_TRUE(a.mirror_rejected);
  EXPECT_TRUE(a.pairs.empty());
}

TEST(Association, MirrorSymmetricMapPicksTheRightHandedSolution) {
  // A map symmetric about the x axis except for one landmark: the reflected clique is as large as
  // the true one but has the wrong orientation, and must lose.
  const std::vector<Vec2> lm{{0, 2}, {0, -2}, {5, 3}, {5, -3}, {9, 0.5}, {2.5, 6}};
  const Pose2 truth{-3, 0.2, 0.05};
  std::mt19937 rng(1);
  auto z = observe(lm, truth, 0.01, rng);
  z.pop_back();  // (2.5, 6) occluded: the rest is symmetric up to 0.5 m
  const auto a = associate(z, mapOf(lm), std::nullopt, Eigen::Matrix3d::Zero(), AssociationOptions{});
  ASSERT_GE(a.pairs.size(), 3u);
  for (auto [i, m] : a.pairs) EXPECT_EQ(z[static_cast<std::size_t>(i)].id, m);
}

TEST(Association, TooFewObservationsGlobalIsRefused) {
  const std::vector<Vec2> lm{{0, 0}, {4, 0}, {1, 3}, {7, 7}};
  std::vector<LandmarkObservation> z{{Vec2(0, 0), Eigen::Matrix2d::Identity() * 1e-4, -1},
                                     {Vec2(4, 0), Eigen::Matrix2d::Identity() * 1e-4, -1}};
  const auto a = associate(z, mapOf(lm), std::nullopt, Eigen::Matrix3d::Zero(), AssociationOptions{});
  EXPECT_TRUE(a.pairs.empty());
}

TEST(Association, SingleLandmarkTrackingNeedsUniqueCandidate) {
  const std::vector<Vec2> lm{{10, 0}, {10, 0.4}, {20, 5}};
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  P.diagonal() << 0.01, 0.01, 1e-4;
  // Near the isolated landmark: accepted.
  std::vector<LandmarkObservation> z1{{Vec2(20.05, 5), Eigen::Matrix2d::Identity() * 1e-3, -1}};
  auto a = associate(z1, mapOf(lm), Pose2{}, P, AssociationOptions{});
  ASSERT_EQ(a.pairs.size(), 1u);
  EXPECT_EQ(a.pairs[0].second, 2);
  // Between two close landmarks: ambiguous, refused.
  std::vector<LandmarkObservation> z2{{Vec2(10, 0.2), Eigen::Matrix2d::Identity() * 1e-2, -1}};
  a = associate(z2, mapOf(lm), Pose2{}, P, AssociationOptions{});
  EXPECT_TRUE(a.pairs.empty());
}

TEST(Relocalise, ReportsQualityAndAmbiguity) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-20, 20);
  std::vector<Vec2> lm;
  for (int i = 0; i < 30; ++i) lm.emplace_back(u(rng), u(rng));
  const Pose2 truth{3, -4, 2.0};
  std::vector<Vec2> seen;
  for (const auto& p : lm)
    if ((p - truth.translation()).norm() < 15) seen.push_back(p);
  auto z = observe(seen, truth, 0.02, rng);
  const auto r = relocalise(z, mapOf(lm), AssociationOptions{});
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->map_from_vehicle.x, truth.x, 0.05);
  EXPECT_NEAR(r->map_from_vehicle.y, truth.y, 0.05);
  EXPECT_GT(r->quality, 0.6);
  EXPECT_FALSE(r->ambiguous);
  // A map made of two identical copies: the answer is ambiguous.
  std::vector<Vec2> twin{{0, 0}, {3, 0}, {0, 2}, {1, 5}};
  std::vector<Vec2> both = twin;
  for (const auto& p : twin) both.push_back(p + Vec2(30, 0));
  std::mt19937 rng2(9);
  auto z2 = observe(twin, Pose2{-2, 0, 0}, 0.005, rng2);
  const auto r2 = relocalise(z2, mapOf(both), AssociationOptions{});
  ASSERT_TRUE(r2.has_value());
  EXPECT_TRUE(r2->ambiguous);
  EXPECT_LT(r2->quality, 0.6);
}

}  // namespace
}  // namespace bisnav
