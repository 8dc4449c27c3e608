// Far single-beam reflectors (docs/map-building.md, session 5): beyond ~7 m a 5 cm reflector is hit
// by one beam of a 0.5-degree scan. The beam passes within the radius r of the centre at a uniform
// offset u, so (1) the tangential error is bounded by r (sigma r / sqrt(3)), not by half the beam
// spacing (0.17 m at 40 m, formerly reported), and (2) the hit lies sqrt(r^2 - u^2) in front of the
// centre, r pi / 4 on average: placing the centre r behind the hit biased it 1.07 cm outwards.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "navigation/perception/landmark_extractor.hpp"

namespace bisnav {
namespace {

LaserScan castOne(const Vec2& c, double r, double sigma, std::mt19937& rng) {
  std::normal_distribution<double> n(0, sigma);
  LaserScan s;
  s.angle_min = -kPi / 2;
  s.angle_increment = rad(0.5);
  s.range_max = 50;
  for (int i = 0; i <= 360; ++i) {
    const double a = s.angle(static_cast<std::size_t>(i));
    const Vec2 d(std::cos(a), std::sin(a));
    double best = std::numeric_limits<double>::infinity();
    float inten = 0.1f;
    const double b = d.dot(c), cc = c.squaredNorm() - r * r, disc2 = b * b - cc;
    if (disc2 >= 0 && b - std::sqrt(disc2) > 0) {
      best = b - std::sqrt(disc2);
      inten = 0.95f;
    }
    s.ranges.push_back(std::isfinite(best) ? static_cast<float>(best + n(rng)) : std::numeric_limits<float>::infinity());
    s.intensities.push_back(inten);
  }
  return s;
}

struct FarStats {
  double radial_mean = 0.0, tangential_rms = 0.0, reported_tangential = 0.0;
  int n = 0;
};

FarStats sweep(const ExtractorOptions& opt, double range) {
  std::mt19937 rng(3);
  FarStats st;
  double ss_t = 0.0, sum_r = 0.0, sum_rep = 0.0;
  // Bearings swept finely across several beam spacings: the beam's offset from the centre is uniform.
  for (int k = 0; k < 400; ++k) {
    const double bearing = rad(10.0) + rad(2.0) * k / 400.0;
    const Vec2 c(range * std::cos(bearing), range * std::sin(bearing));
    const auto r = extractReflectors(castOne(c, opt.reflector_radius, 0.005, rng), opt);
    if (!r.ok() || r->landmarks.size() != 1 || r->landmarks[0].beams != 1) continue;
    const ExtractedLandmark& l = r->landmarks[0];
    const Vec2 radial = c / c.norm(), tangential(-radial.y(), radial.x());
    const Vec2 e = l.centre - c;
    sum_r += e.dot(radial);
    ss_t += e.dot(tangential) * e.dot(tangential);
    sum_rep += std::sqrt(tangential.dot(l.covariance * tangential));
    ++st.n;
  }
  if (st.n > 0) {
    st.radial_mean = sum_r / st.n;
    st.tangential_rms = std::sqrt(ss_t / st.n);
    st.reported_tangential = sum_rep / st.n;
  }
  return st;
}

TEST(LandmarkExtractor, FarSingleBeamReflectorIsUnbiasedWithATangentialSigmaBoundedByItsRadius) {
  ExtractorOptions before;
  before.bound_quantisation_by_radius = false;
  before.single_beam_mean_depth = false;
  for (double range : {20.0, 40.0}) {
    const FarStats now = sweep(ExtractorOptions{}, range);
    const FarStats old = sweep(before, range);
    std::printf("%.0f m: %d single-beam detections; radial bias %+.4f m (before %+.4f), tangential rms %.4f m, "
                "reported %.4f m (before %.4f)\n",
                range, now.n, now.radial_mean, old.radial_mean, now.tangential_rms, now.reported_tangential,
                old.reported_tangential);
    ASSERT_GT(now.n, 50);
    EXPECT_LT(std::abs(now.radial_mean), 0.003);
    EXPECT_GT(std::abs(old.radial_mean), 0.008);  // the former placement r behind the hit
    EXPECT_GE(now.reported_tangential, 0.9 * now.tangential_rms);
    EXPECT_LT(now.reported_tangential, 1.5 * now.tangential_rms);
    EXPECT_GT(old.reported_tangential, 3.0 * now.tangential_rms);
  }
}

}  // namespace
}  // namespace bisnav
