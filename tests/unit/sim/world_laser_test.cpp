// Laser ray casting against analytic geometry (wall, cylinder, occlusion), reflector intensity,
// and the grid index against a brute-force caster on random rays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/laser.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {
namespace {

std::shared_ptr<const World> makeWorld(WorldSpec spec) {
  auto w = World::create(std::move(spec));
  EXPECT_TRUE(w.ok());
  return *w;
}

PolygonObstacle box(double x0, double y0, double x1, double y1, double refl = 0.2) {
  PolygonObstacle p;
  p.points = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  p.kind = ObstacleKind::kWall;
  p.reflectivity = refl;
  return p;
}

TEST(SimWorld, RayAgainstWallIsAnalytic) {
  WorldSpec s;
  s.polygons.push_back(box(10.0, -50.0, 11.0, 50.0));  // wall face at x = 10
  const auto w = makeWorld(s);
  for (double a : {0.0, 0.3, -0.7, 1.2}) {
    const RayHit h = w->castRay({0.0, 0.0}, {std::cos(a), std::sin(a)}, 100.0);
    ASSERT_TRUE(h.hit);
    EXPECT_NEAR(h.range, 10.0 / std::cos(a), 1e-9) << a;
  }
  EXPECT_FALSE(w->castRay({0.0, 0.0}, {-1.0, 0.0}, 100.0).hit);
  EXPECT_FALSE(w->castRay({0.0, 0.0}, {1.0, 0.0}, 9.5).hit);  // beyond max range
}

TEST(SimWorld, RayAgainstCylinderAndOcclusion) {
  WorldSpec s;
  s.cylinders.push_back({{20.0, 0.0}, 1.0, ObstacleKind::kTree, 0.1, "far"});
  s.cylinders.push_back({{10.0, 0.0}, 0.5, ObstacleKind::kPole, 0.2, "near"});
  const auto w = makeWorld(s);
  RayHit h = w->castRay({0.0, 0.0}, {1.0, 0.0}, 50.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range, 9.5, 1e-9);  // the near pole occludes the far tree
  EXPECT_TRUE(h.cylinder);
  EXPECT_EQ(h.index, 1);
  // Off-centre ray at lateral offset 0.8 misses the pole (r = 0.5) and hits the tree at 20 - sqrt(1 - 0.64).
  h = w->castRay({0.0, 0.8}, {1.0, 0.0}, 50.0);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.range, 20.0 - std::sqrt(1.0 - 0.64), 1e-9);
  EXPECT_EQ(h.index, 0);
}

TEST(SimLaser, ReflectorsAreBrightAndRangesNoisyAsConfigured) {
  WorldSpec s;
  s.polygons.push_back(box(15.0, -40.0, 16.0, 40.0, 0.2));
  s.cylinders.push_back({{8.0, 0.0}, 0.05, ObstacleKind::kReflector, 0.95, "R1"});
  const auto w = makeWorld(s);
  LaserConfig cfg;
  cfg.vehicle_from_laser = Pose2{};
  SimLaser laser(cfg, 42);
  ASSERT_EQ(static_cast<int>(laser.config().beams), 361);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 50; ++k) {
    const LaserScan sc = laser.scan(0.0, [](double) { return Pose2{}; }, *w, {});
    ASSERT_EQ(sc.size(), 361u);
    EXPECT_NEAR(sc.angle_increment, bisnav::rad(0.5), 1e-12);
    // Beam 180 points straight ahead, onto the reflector.
    EXPECT_NEAR(sc.ranges[180], 7.95, 0.06);
    EXPECT_GT(sc.intensities[180], 0.8f);
    // Beam 200 (+10 deg) hits the wall at 15 / cos(10 deg): dim.
    EXPECT_LT(sc.intensities[200], 0.3f);
    const double e = sc.ranges[200] - 15.0 / std::cos(bisnav::rad(10.0));
    sum += e;
    sum2 += e * e;
    ++n;
    // Beams pointing along the wall's extent backward miss: -90 deg beam 0 goes to y = -inf, no wall.
    EXPECT_FALSE(sc.valid(0));
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.006);
  EXPECT_NEAR(sd, 0.01, 0.004);
}

TEST(SimLaser, PedestrianCircleIsSeen) {
  WorldSpec s;
  const auto w = makeWorld(s);
  LaserConfig cfg;
  cfg.vehicle_from_laser = Pose2{};
  cfg.range_sigma = 0.0;
  SimLaser laser(cfg, 1);
  Pedestrian p;
  p.position = Vec2(5.0, 0.0);
  p.radius = 0.25;
  const LaserScan sc = laser.scan(0.0, [](double) { return Pose2{}; }, *w, {p});
  EXPECT_NEAR(sc.ranges[180], 4.75, 1e-5);
  EXPECT_LT(sc.intensities[180], 0.3f);
}

// The ground truth of whom the beams returned from (the collision monitor's unseen-contact diagnosis):
// a pedestrian in the field, not one behind the laser nor one hidden behind another, each id once.
TEST(SimLaser, ReportsThePedestriansItsBeamsReturnedFrom) {
  WorldSpec s;
  const auto w = makeWorld(s);
  LaserConfig cfg;
  cfg.vehicle_from_laser = Pose2{};
  SimLaser laser(cfg, 1);
  std::vector<Pedestrian> peds(3);
  peds[0].id = 11;  // ahead: several beams
  peds[0].position = Vec2(5.0, 0.0);
  peds[1].id = 12;  // behind the 180-degree laser
  peds[1].position = Vec2(-3.0, 0.5);
  peds[2].id = 13;  // right behind 11, in its shadow
  peds[2].position = Vec2(9.0, 0.0);
  std::vector<int> hits{99};  // cleared first
  laser.scan(0.0, [](double) { return Pose2{}; }, *w, peds, &hits);
  EXPECT_EQ(hits, std::vector<int>{11});
  peds[0].position = Vec2(5.0, 3.0);  // out of the way: 13 is seen too
  laser.scan(0.14, [](double) { return Pose2{}; }, *w, peds, &hits);
  std::sort(hits.begin(), hits.end());
  EXPECT_EQ(hits, (std::vector<int>{11, 13}));
}

// The grid traversal must return exactly what testing every primitive returns.
TEST(SimWorld, GridIndexMatchesBruteForce) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 60.0), ur(0.05, 2.0), ua(-3.14159, 3.14159);
  WorldSpec s;
  s.cell_size = 1.5;
  for (int i = 0; i < 60; ++i) {
    const double x = u(rng), y = u(rng), a = ur(rng), b = ur(rng);
    s.polygons.push_back(box(x, y, x + a, y + b));
  }
  for (int i = 0; i < 40; ++i) s.cylinders.push_back({{u(rng), u(rng)}, ur(rng) * 0.5, ObstacleKind::kTree, 0.1, ""});
  const auto w = makeWorld(s);
  for (int k = 0; k < 3000; ++k) {
    const Vec2 o(u(rng) * 1.2 - 6.0, u(rng) * 1.2 - 6.0);
    const double a = ua(rng);
    const Vec2 d(std::cos(a), std::sin(a));
    double best = 50.0;
    for (const auto& poly : s.polygons)
      for (std::size_t i = 0; i < poly.points.size(); ++i)
        best = std::min(best, raySegment(o, d, poly.points[i], poly.points[(i + 1) % poly.points.size()]));
    for (const auto& c : s.cylinders) best = std::min(best, rayCircle(o, d, c.centre, c.radius));
    const RayHit h = w->castRay(o, d, 50.0);
    ASSERT_NEAR(h.range, best, 1e-9) << "ray " << k;
  }
}

TEST(SimWorld, RejectsBadGeometryNamingIt) {
  WorldSpec s;
  s.name = "bad";
  PolygonObstacle p;
  p.points = {{0, 0}, {1, 0}};
  p.name = "sliver";
  s.polygons.push_back(p);
  const auto w = World::create(s);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find("sliver"), std::string::npos);
}

}  // namespace
}  // namespace bisnav::sim
