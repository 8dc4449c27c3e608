// Steering-method properties in the style of OMPL's sanityChecks() (tech-notes §6.2, §7 item 8).
#include "navigation/planning/steering.hpp"

#include <gtest/gtest.h>

#include <random>

namespace bisnav {
namespace {

double configDist(const FlatConfig& a, const FlatConfig& b) {
  return std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + std::pow(angleDiff(a.tau, b.tau), 2) +
                   (a.kappa - b.kappa) * (a.kappa - b.kappa));
}

TEST(Steering, ReferenceVectorsOfTechNotes) {
  const FlatConfig q1{0, 0, 0, 0.1}, q2{4, 1.5, 0.3, -0.05};
  FlatLocalPath lp(q1, q2);
  EXPECT_NEAR(lp.v2(), 4.398426, 1e-6);
  const FlatPoint m = lp.at(0.5);
  EXPECT_NEAR(m.p.x(), 2.060234, 1e-6);
  EXPECT_NEAR(m.p.y(), 0.488427, 1e-6);
  EXPECT_NEAR(m.tau, 0.552171, 1e-6);
  EXPECT_NEAR(m.kappa, 0.183313, 1e-6);
  FlatLocalPath rev({0, 0, 0, 0}, {-3.0, 0.8, 0.2, 0.0});
  EXPECT_NEAR(rev.v2(), -3.0, 1e-12);
  EXPECT_EQ(rev.direction(), -1);
  EXPECT_LT(configDist(rev.at(1.0).config(), {-3.0, 0.8, 0.2, 0.0}), 1e-9);
}

TEST(Steering, EndpointsExactForRandomPairs) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int tested = 0;
  for (int i = 0; i < 500; ++i) {
    const FlatConfig a{5 * u(rng), 5 * u(rng), 3 * u(rng), 0.5 * u(rng)};
    const FlatConfig b{5 * u(rng), 5 * u(rng), 3 * u(rng), 0.5 * u(rng)};
    FlatLocalPath lp(a, b);
    if (lp.degenerate()) continue;
    ++tested;
    EXPECT_LT(configDist(lp.at(0.0).config(), a), 1e-9);
    EXPECT_LT(configDist(lp.at(1.0).config(), b), 1e-9);
    const auto pts = lp.sample(0.05, 1.0);
    EXPECT_EQ(pts.front().config().x, a.x);
    EXPECT_EQ(pts.back().config().kappa, b.kappa);
  }
  EXPECT_GT(tested, 300);
}

// tau, kappa and dkappa/ds agree with finite differences of the curve (forward and reverse).
TEST(Steering, DerivativesConsistent) {
  for (const FlatConfig& q2 : {FlatConfig{4, 1.5, 0.3, -0.05}, FlatConfig{-3, 0.8, 0.2, 0.1}}) {
    FlatLocalPath lp({0, 0, 0, 0.1}, q2);
    const auto pts = lp.sample(0.002, 0.0);
    for (std::size_t i = 2; i + 2 < pts.size(); i += 37) {
      const Vec2 d = pts[i + 1].p - pts[i - 1].p;
      const double heading = std::atan2(d.y(), d.x()) + (lp.direction() < 0 ? kPi : 0.0);
      EXPECT_NEAR(angleDiff(pts[i].tau, heading), 0.0, 1e-4);
      const double ds = pts[i + 1].s - pts[i - 1].s;
      const double k_fd = lp.direction() * angleDiff(pts[i + 1].tau, pts[i - 1].tau) / ds;
      EXPECT_NEAR(pts[i].kappa, k_fd, 1e-3);
      EXPECT_NEAR(pts[i].dkappa_ds, (pts[i + 1].kappa - pts[i - 1].kappa) / ds, 2e-3);
      EXPECT_EQ(pts[i].dir, lp.direction());
    }
  }
}

// Topological property on kinematically compatible neighbours: the path shrinks to the start as
// the goal approaches it along the canonical curve (tech-notes §6.2, O(eps)).
TEST(Steering, ConvergesToStartAsGoalApproaches) {
  const FlatConfig q1{1.0, -2.0, 0.7, 0.3};
  double prev = 1e9;
  for (double eps : {0.3, 0.1, 0.03, 0.01}) {
    const CurveDerivatives c = canonicalCurve(q1, eps);
    const FlatConfig q2{c.p.x(), c.p.y(), q1.tau + q1.kappa * eps, q1.kappa + 0.2 * eps};
    FlatLocalPath lp(q1, q2);
    ASSERT_FALSE(lp.degenerate());
    double worst = 0.0;
    for (const FlatPoint& f : lp.sample(0.001, 0.0)) worst = std::max(worst, configDist(f.config(), q1));
    EXPECT_LT(worst, 2.0 * eps) << eps;
    EXPECT_LT(worst, prev);
    prev = worst;
  }
}

TEST(Steering, LateralOffsetIsDegenerate) {  // §6.2 caution: v2 = 0 for a pure lateral move
  FlatLocalPath lp({0, 0, 0, 0}, {0, 1.0, 0, 0});
  EXPECT_TRUE(lp.degenerate());
  std::vector<FlatPoint> pts = lp.sample(0.05, 1.0);
  EXPECT_FALSE(lp.admissible(pts, 1.0, 1.0, 100.0));
}

}  // namespace
}  // namespace bisnav
