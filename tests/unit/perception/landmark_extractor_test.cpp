// Reflector and pole extraction (issue 4 §1): centre accuracy of the known-radius circle fit,
// ambiguous clusters rejected, NaN ranges and zero valid beams.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "navigation/perception/landmark_extractor.hpp"

namespace bisnav {
namespace {

struct Disc {
  Vec2 c;
  double r;
  float intensity;
};

// Ray-cast a 180-degree, 0.25-degree scan against discs in front of a dark wall at x = wall_x.
LaserScan castScan(const std::vector<Disc>& discs, double wall_x, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, sigma);
  LaserScan s;
  s.angle_min = -kPi / 2;
  s.angle_increment = rad(0.25);
  s.range_max = 50;
  for (int i = 0; i <= 720; ++i) {
    const double a = s.angle(static_cast<std::size_t>(i));
    const Vec2 d(std::cos(a), std::sin(a));
    double best = d.x() > 1e-6 ? wall_x / d.x() : std::numeric_limits<double>::infinity();
    float inten = 0.1f;
    for (const auto& disc : discs) {
      const double b = d.dot(disc.c), cc = disc.c.squaredNorm() - disc.r * disc.r, disc2 = b * b - cc;
      if (disc2 < 0) continue;
      const double t = b - std::sqrt(disc2);
      if (t > 0 && t < best) {
        best = t;
        inten = disc.intensity;
      }
    }
    s.ranges.push_back(std::isfinite(best) && best < 49 ? static_cast<float>(best + n(rng)) : std::numeric_limits<float>::infinity());
    s.intensities.push_back(inten);
  }
  return s;
}

TEST(LandmarkExtractor, ReflectorCentresWithinAFewMillimetres) {
  const std::vector<Disc> discs{{{5, 1}, 0.05, 0.95f}, {{8, -3}, 0.05, 0.9f}, {{12, 4}, 0.05, 0.92f}, {{3, -0.5}, 0.05, 0.97f}};
  const LaserScan s = castScan(discs, 20, 0.005, 1);
  const auto r = extractReflectors(s);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  ASSERT_EQ(r->landmarks.size(), discs.size());
  for (const auto& d : discs) {
    double best = 1e9;
    const ExtractedLandmark* m = nullptr;
    for (const auto& l : r->landmarks)
      if ((l.centre - d.c).norm() < best) {
        best = (l.centre - d.c).norm();
        m = &l;
      }
    EXPECT_LT(best, 0.02) << "reflector at " << d.c.transpose();
    ASSERT_NE(m, nullptr);
    // The stated covariance covers the error (3 sigma).
    EXPECT_LT(best, 3.0 * std::sqrt(m->covariance.trace()) + 0.005);
  }
}

TEST(LandmarkExtractor, VehicleFrameUsesLaserMounting) {
  LaserScan s = castScan({{{6, 0}, 0.05, 0.95f}}, 20, 0.0, 2);
  s.vehicle_from_laser = Pose2{1.5, 0.0, 0.0};
  const auto r = extractReflectors(s);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->landmarks.size(), 1u);
  EXPECT_NEAR(r->landmarks[0].centre.x(), 7.5, 0.01);
}

TEST(LandmarkExtractor, AmbiguousClustersAreRejected) {
  // Two reflectors touching (merged cluster, too wide) and a reflective strip on the wall.
  const std::vector<Disc> discs{{{6, 1.0}, 0.05, 0.95f}, {{6, 1.1}, 0.05, 0.95f}, {{7, -2}, 0.05, 0.95f}};
  LaserScan s = castScan(discs, 20, 0.002, 3);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double y = s.ranges[i] * std::sin(s.angle(i));
    if (s.ranges[i] > 19 && y > 3 && y < 4) s.intensities[i] = 0.95f;  // 1 m strip on the wall
  }
  const auto r = extractReflectors(s);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->landmarks.size(), 1u);
  EXPECT_NEAR(r->landmarks[0].centre.y(), -2, 0.02);
  EXPECT_GE(r->stats.rejected_wide, 1u);  // the strip
  EXPECT_GE(r->stats.rejected_wide + r->stats.rejected_fit + r->stats.rejected_truncated, 2u);
}

TEST(LandmarkExtractor, PartlyOccludedReflectorIsRejected) {
  // A dark post in front of the reflector cuts it in half.
  const std::vector<Disc> discs{{{8, 0}, 0.05, 0.95f}, {{4, -0.025}, 0.03, 0.1f}};
  const auto r = extractReflectors(castScan(discs, 20, 0.0, 4));
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->landmarks.empty());
  EXPECT_EQ(r->stats.rejected_truncated, 1u);
}

TEST(LandmarkExtractor, NanRangesAndZeroValidBeams) {
  LaserScan s = castScan({{{5, 1}, 0.05, 0.95f}}, 20, 0.0, 5);
  for (std::size_t i = 0; i < s.size(); i += 3) s.ranges[i] = std::numeric_limits<float>::quiet_NaN();
  const auto r = extractReflectors(s);
  ASSERT_TRUE(r.ok());  // NaN beams are simply not used
  for (auto& x : s.ranges) x = std::numeric_limits<float>::quiet_NaN();
  const auto bad = extractReflectors(s);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(bad.error().message.find("zero valid beams"), std::string::npos);
  LaserScan no_int = castScan({}, 20, 0.0, 6);
  no_int.intensities.clear();
  EXPECT_FALSE(extractReflectors(no_int).ok());
  EXPECT_TRUE(extractPoles(no_int).ok());
}

TEST(LandmarkExtractor, PolesWithoutIntensity) {
  // Trees of radius 0.15-0.3 m in front of a far wall; no intensities.
  const std::vector<Disc> discs{{{6, 2}, 0.2, 0.1f}, {{9, -3}, 0.3, 0.1f}, {{12, 1}, 0.15, 0.1f}};
  LaserScan s = castScan(discs, 25, 0.005, 7);
  s.intensities.clear();
  const auto r = extractPoles(s);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->landmarks.size(), 3u);
  for (const auto& d : discs) {
    double best = 1e9, rad_err = 0;
    for (const auto& l : r->landmarks)
      if ((l.centre - d.c).norm() < best) {
        best = (l.centre - d.c).norm();
        rad_err = std::abs(l.radius - d.r);
      }
    EXPECT_LT(best, 0.05);
    EXPECT_LT(rad_err, 0.05);
  }
}

TEST(CircleFit, KnownRadiusSinglePointPutsCentreBehind) {
  Vec2 c;
  double rms = 0;
  ASSERT_TRUE(fitCircleKnownRadius({Vec2(4, 0)}, 0.05, Vec2::Zero(), c, rms));
  EXPECT_NEAR(c.x(), 4.05, 1e-9);
  EXPECT_NEAR(c.y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace bisnav
