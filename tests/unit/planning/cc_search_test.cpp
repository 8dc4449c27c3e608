// The flat-space primitive search's building blocks (navigation/planning/internal/cc_search.hpp):
// primitives (curvature continuity, sharpness, exact arcs), the holonomic step, leg joining at cusps,
// and the certified sweep of LocalPlanner.
#include "navigation/planning/internal/cc_search.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "navigation/planning/internal/disc_sweep.hpp"
#include "navigation/planning/internal/rs_search.hpp"
#include "tests/unit/planning/test_maps.hpp"
#include "tests/unit/test_vehicle.hpp"

namespace bisnav::planning_internal {
namespace {

TEST(CcSearch, PrimitiveIsClothoidThenArcWithBoundedSharpness) {
  const FlatConfig q0{1.0, 2.0, 0.3, -0.2};
  const double sigma = 2.0, target = 0.5, len = 1.2;
  const auto pts = samplePrimitive(q0, 1, target, sigma, len, 0.1, 0.01);
  ASSERT_GE(pts.size(), 100u);
  EXPECT_DOUBLE_EQ(pts.front().p.x(), 1.0);
  EXPECT_DOUBLE_EQ(pts.front().kappa, -0.2);
  EXPECT_NEAR(pts.back().s, len, 1e-12);
  EXPECT_NEAR(pts.back().kappa, target, 1e-12);  // 0.7 of change at 2 /m^2 takes 0.35 m < 1.2 m
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double ds = pts[i].s - pts[i - 1].s;
    EXPECT_GT(ds, 0.0);
    EXPECT_LE(std::abs(pts[i].kappa - pts[i - 1].kappa), sigma * ds * (1 + 1e-9) + 1e-12) << i;
    // Heading follows the curvature: tau' = kappa (forward).
    EXPECT_NEAR(pts[i].tau - pts[i - 1].tau, 0.5 * (pts[i].kappa + pts[i - 1].kappa) * ds, 1e-9) << i;
    // Unit speed: the chord never exceeds the arc.
    EXPECT_LE((pts[i].p - pts[i - 1].p).norm(), ds + 1e-12);
  }
  // The constant-curvature tail is an exact arc: its end matches the closed form from where the
  // ramp ended (kappa reaches the target after (target - k0) / sigma).
  const double s_ramp = (target - q0.kappa) / sigma;
  std::size_t k = 0;
  while (pts[k].s < s_ramp + 0.1) ++k;
  const FlatConfig qa = pts[k].config();
  const FlatConfig qb = alongWord(qa, {{target, len - pts[k].s, 1}}, len - pts[k].s);
  EXPECT_NEAR(qb.x, pts.back().p.x(), 1e-9);
  EXPECT_NEAR(qb.y, pts.back().p.y(), 1e-9);
}

TEST(CcSearch, ReverseArcRetracesForward) {
  // An arc driven forward, then the same curvature in reverse from its end, returns to the start
  // (the goal tree reverses primitives).
  const auto arc_f = samplePrimitive(FlatConfig{0, 0, 0, 0.6}, 1, 0.6, 1.0, 1.0, 0.1, 0.01);
  const auto arc_b = samplePrimitive(arc_f.back().config(), -1, 0.6, 1.0, 1.0, 0.1, 0.01);
  EXPECT_NEAR(arc_b.back().p.x(), 0.0, 1e-9);
  EXPECT_NEAR(arc_b.back().p.y(), 0.0, 1e-9);
  EXPECT_NEAR(arc_b.back().tau, 0.0, 1e-9);
}

TEST(CcSearch, HolonomicHeuristicIsShortestGridPathAndSeesWalls) {
  OccupancyGrid g = test::freeGrid(20, 10);
  test::box(g, 9.5, 0, 10.5, 8);  // a wall with a 2 m gap at the top
  const auto f = test::field(g);
  const CoarseFree cf = CoarseFree::build(*f, 0.3, 0.2);
  const HolonomicHeuristic h(cf, Vec2(15, 2));
  EXPECT_NEAR(h.at(Vec2(15, 2)), 0.0, 0.21);
  // Around the wall's end (y = 8 + the disc): 2 x octile(5, 6.4) = 16.9 m; the straight line is 10 m.
  EXPECT_GT(h.at(Vec2(5, 2)), 15.5);
  EXPECT_LT(h.at(Vec2(5, 2)), 18.5);
  // A closed wall: unreachable.
  test::box(g, 9.5, 8, 10.5, 10);
  const CoarseFree closed = CoarseFree::build(*test::field(g), 0.3, 0.2);
  EXPECT_FALSE(HolonomicHeuristic(closed, Vec2(15, 2)).reachable(Vec2(5, 2)));
}

TEST(CcSearch, JoinLegsKeepsCuspsAndUnwrapsHeading) {
  std::vector<FlatPoint> a(3), b(3);
  for (int i = 0; i < 3; ++i) {
    a[i].p = Vec2(0.01 * i, 0);
    a[i].s = 0.01 * i;
    a[i].tau = kPi - 0.001;
    a[i].dir = 1;
    b[i].p = Vec2(0.02 - 0.01 * i, 0);
    b[i].s = 0.01 * i;
    b[i].tau = -kPi - 0.001 + 2 * kPi - 2 * kPi;  // same heading, wrapped the other way
    b[i].dir = -1;
  }
  const auto j = joinLegs({a, b});
  ASSERT_EQ(j.size(), 6u);  // the joint twice: one sample per direction
  EXPECT_EQ(j[2].dir, 1);
  EXPECT_EQ(j[3].dir, -1);
  EXPECT_DOUBLE_EQ(j[3].s, j[2].s);
  for (const FlatPoint& p : j) EXPECT_NEAR(p.tau, kPi - 0.001, 1e-12);
  EXPECT_NEAR(j.back().s, 0.04, 1e-12);
}

TEST(CcSearch, CertifiedClearanceNeverExceedsExactAndAgreesOnValidity) {
  OccupancyGrid g = test::freeGrid(12, 8);
  test::box(g, 5, 3, 6, 5);
  auto model = test::cycab();
  const auto f = test::field(g);
  const FootprintChecker chk(model, f, 0.1);
  PlannerOptions o;
  o.safety_margin_m = 0.1;
  const LocalPlanner lp(*model, chk, o);
  for (double x = 1; x < 11; x += 0.37)
    for (double y = 1; y < 7; y += 0.29)
      for (double t = -3; t < 3; t += 0.7) {
        const FlatConfig q{x, y, t, 0.2};
        const double c = lp.clearance(q), e = lp.exactClearance(q);
        EXPECT_LE(c, e + 1e-12);
        EXPECT_EQ(c >= 0.1, e >= 0.1) << x << " " << y << " " << t;
      }
}

TEST(CcSearch, DiscSweepIsCertifiedAgainstTheExactFootprint) {
  // Arcs and clothoids driven past a pillar with the per-disc sweep (disc_sweep.hpp), compared with
  // the exact footprint clearance sampled every millimetre along the same primitive: a sweep that
  // passes never hides a pose below the margin by more than the kSweepMinStep floor allows
  // (sqrt2 x half the floor), and one that fails really met a pose below the margin.
  OccupancyGrid g = test::freeGrid(14, 10);
  test::box(g, 6.5, 4.2, 7.3, 5.0);
  auto model = test::cycab();
  const auto f = test::field(g);
  const double margin = 0.1;
  const FootprintChecker chk(model, f, margin);
  PlannerOptions o;
  o.safety_margin_m = margin;
  const LocalPlanner lp(*model, chk, o);
  DiscSweep sw(lp, margin);
  const double floor_dip = kFieldLipschitz * 0.5 * kSweepMinStep + 1e-9;
  int passed = 0, failed = 0;
  for (double y = 2.0; y <= 8.0; y += 0.3)
    for (double k0 : {-0.3, 0.0, 0.3})
      for (double target : {-0.4, 0.0, 0.4}) {
        const FlatConfig q0{2.0, y, 0.1 * (y - 5.0), k0};
        if (lp.exactClearance(q0) < margin) continue;
        const double len = 6.0, sigma = 0.5;
        // Sweep pieces 5 cm long (poses inside interpolated), exact samples every 2 mm.
        const auto pts = samplePrimitive(q0, 1, target, sigma, len, 0.05, 0.05);
        const auto fine = samplePrimitive(q0, 1, target, sigma, len, 0.05, 0.002);
        ASSERT_TRUE(sw.reset(q0));
        bool ok = true;
        for (std::size_t i = 1; i < pts.size() && ok; ++i) {
          const FlatPoint &a = pts[i - 1], &b = pts[i];
          const double ds = b.s - a.s;
          ok = sw.advance(ds + lp.shiftPerKappa() * std::abs(b.kappa - a.kappa), ds * std::max(std::abs(a.kappa), std::abs(b.kappa)),
                          [&](double u) {
                            return FlatConfig{a.p.x() + u * (b.p.x() - a.p.x()), a.p.y() + u * (b.p.y() - a.p.y()),
                                              a.tau + u * (b.tau - a.tau), a.kappa + u * (b.kappa - a.kappa)};
                          });
        }
        if (ok) ok = sw.settle(pts.back().config());
        double min_exact = 1e300;
        for (const FlatPoint& p : fine) min_exact = std::min(min_exact, lp.exactClearance(p.config()));
        if (ok) {
          ++passed;
          EXPECT_GE(min_exact, margin - floor_dip) << "y " << y << " k0 " << k0 << " target " << target;
          EXPECT_GE(sw.lowerBound(), margin);
          EXPECT_LE(sw.lowerBound(), lp.exactClearance(pts.back().config()) + 1e-9);
        } else {
          ++failed;
          EXPECT_LT(min_exact, margin + 1e-9) << "y " << y << " k0 " << k0 << " target " << target;
        }
      }
  EXPECT_GT(passed, 20);
  EXPECT_GT(failed, 20);
}


// The forward-only steering word (Dubins): ends exactly at the target, drives forward only, is never
// shorter than the RS word (which may reverse), and does not abort on long distances (OMPL 1.5's
// DubinsStateSpace asserted on its own rounding for a pair tens of radii apart).
TEST(CcSearch, DubinsWordEndsAtTheTargetForwardOnly) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-60.0, 60.0), ang(-kPi, kPi);
  const double rho = 1.84;
  for (int i = 0; i < 2000; ++i) {
    FlatConfig a{pos(rng), pos(rng), ang(rng), 0.0}, b{pos(rng), pos(rng), ang(rng), 0.0};
    if (i % 4 == 0) b = FlatConfig{a.x + 0.3 * std::cos(ang(rng)), a.y + 0.3 * std::sin(ang(rng)), ang(rng), 0.0};  // near pairs
    const std::vector<CurvatureSegment> w = planning_internal::dubinsWord(a, b, rho);
    ASSERT_FALSE(w.empty()) << i;
    for (const CurvatureSegment& s : w) {
      EXPECT_EQ(s.dir, 1);
      EXPECT_TRUE(std::abs(s.kappa) < 1e-12 || std::abs(std::abs(s.kappa) - 1.0 / rho) < 1e-12);
    }
    const double len = planning_internal::wordLength(w);
    const FlatConfig e = planning_internal::alongWord(a, w, len);
    EXPECT_NEAR(e.x, b.x, 1e-5) << i;
    EXPECT_NEAR(e.y, b.y, 1e-5) << i;
    EXPECT_NEAR(angleDiff(e.tau, b.tau), 0.0, 1e-6) << i;
    EXPECT_GE(len, planning_internal::wordLength(planning_internal::rsWord(a, b, rho)) - 1e-6) << i;
  }
  // A goal straight behind with the same heading: the RS word just reverses, the forward word must turn
  // a full circle (at least 2 pi rho).
  const FlatConfig a{0.0, 0.0, 0.0, 0.0}, b{-5.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(planning_internal::wordLength(planning_internal::rsWord(a, b, rho)), 5.0, 1e-9);
  EXPECT_GE(planning_internal::wordLength(planning_internal::dubinsWord(a, b, rho)), 2.0 * kPi * rho);
  // Coincident configurations, any heading: the empty word (length 0), not a full loop (the heuristic at
  // the goal would be 2 pi rho).
  for (double th : {0.0, 1.0, -2.5, 3.1}) {
    const FlatConfig c{3.0, -4.0, th, 0.0};
    EXPECT_NEAR(planning_internal::wordLength(planning_internal::dubinsWord(c, c, rho)), 0.0, 1e-9) << th;
  }
}

}  // namespace
}  // namespace bisnav::planning_internal
