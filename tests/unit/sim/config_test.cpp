// World / scenario / driver configuration: the shipped files load, bad input is named with
// file:line and key, and the manual driver follows its route in a short run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "drivers/sim/world.hpp"
#include "server/runtime/scenario_config.hpp"
#include "server/runtime/scenario_runner.hpp"
#include "server/runtime/world_config.hpp"

namespace bisnav {
namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(SimConfig, DefaultCarParkMatchesTheDesign) {
  auto spec = loadWorldFile("config/worlds/carpark.yaml");
  ASSERT_TRUE(spec.ok()) << spec.error().toString();
  int reflectors = 0, trees = 0, cars = 0;
  for (const auto& c : spec->cylinders) {
    if (c.kind == sim::ObstacleKind::kReflector) {
      ++reflectors;
      EXPECT_NEAR(c.radius, 0.05, 1e-12);
      EXPECT_GT(c.reflectivity, 0.8);
    }
    if (c.kind == sim::ObstacleKind::kTree) ++trees;
  }
  for (const auto& p : spec->polygons) cars += p.kind == sim::ObstacleKind::kCar;
  EXPECT_GE(reflectors, 25);
  EXPECT_LE(reflectors, 40);
  EXPECT_GT(trees, 0);
  EXPECT_GT(cars, 150);
  auto w = sim::World::create(*spec);
  ASSERT_TRUE(w.ok());
  const Vec2 ext = (*w)->boundsMax() - (*w)->boundsMin();
  EXPECT_GT(ext.x() * ext.y(), 9000.0);
  EXPECT_LT(ext.x() * ext.y(), 14000.0);
}

TEST(SimConfig, WorldErrorsNameFileLineAndKey) {
  const std::string f = writeTemp("bisnav_bad_world.yaml",
                                  "world:\n  name: x\n  cylinders:\n    - {kind: tree, centre: [1, 2], radius: -1}\n");
  auto r = loadWorldFile(f);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bisnav_bad_world.yaml:4"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("radius"), std::string::npos) << r.error().message;
  const std::string g = writeTemp("bisnav_bad_world2.yaml", "world:\n  polygns: []\n");
  r = loadWorldFile(g);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("polygns"), std::string::npos) << r.error().message;
}

TEST(SimConfig, ShippedScenariosLoad) {
  for (const char* f : {"config/scenarios/carpark_mapping_drive.yaml", "config/scenarios/aggressive_pedestrians.yaml"}) {
    auto s = loadScenarioFile(f);
    ASSERT_TRUE(s.ok()) << s.error().toString();
    EXPECT_EQ(s->driver_type, "manual");
  }
  if (std::filesystem::exists("../shared")) {
    auto s = loadScenarioFile("config/scenarios/crowd_eth_replay.yaml");
    ASSERT_TRUE(s.ok()) << s.error().toString();
    EXPECT_EQ(s->replays.size(), 2u);
  }
}

// A scenario file in the temp folder: the car park, the CyCab, a start in lane 1, then `rest` (YAML lines
// under scenario:, each starting with two spaces).
std::string scenarioFile(const std::string& name, const std::string& rest) {
  const std::string dir = std::filesystem::current_path().string();
  return writeTemp(name, "scenario:\n  world: " + dir + "/config/worlds/carpark.yaml\n  vehicle: " + dir +
                             "/config/vehicle/cycab.yaml\n  start: {x: 5, y: 9.5}\n" + rest);
}

TEST(SimConfig, ScenarioErrorsAreNamedAndNothingStarts) {
  const std::string route = "  driver: {type: manual, route: [[0, 0], [1, 1]]}\n";
  const std::string f = scenarioFile("bisnav_bad_scn.yaml",
                                     "  pedestrians:\n    replay:\n"
                                     "      - {format: eth_ucy, file: /nonexistent/peds.txt, seconds_per_frame: 0.04}\n" + route);
  auto r = loadScenarioFile(f);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bisnav_bad_scn.yaml:7"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("/nonexistent/peds.txt"), std::string::npos) << r.error().message;

  r = loadScenarioFile(scenarioFile("bisnav_bad_walk.yaml",
                                    "  pedestrians:\n    replay:\n"
                                    "      - {format: eth_ucy, file: /nonexistent/peds.txt, seconds_per_frame: 0.04, walk_in_s: -2}\n" +
                                        route));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("walk_in_s"), std::string::npos) << r.error().message;

  r = loadScenarioFile(scenarioFile("bisnav_bad_rear.yaml", "  rear_laser: {beams: 271, fov_deg: 270}\n" + route));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("mount"), std::string::npos) << r.error().message;
  r = loadScenarioFile(scenarioFile(
      "bisnav_rear.yaml", "  rear_laser: {beams: 271, fov_deg: 270, mount: {x: -0.35, y: 0, yaw_deg: 180}}\n" + route));
  ASSERT_TRUE(r.ok()) << r.error().toString();
  ASSERT_TRUE(r->sim.rear_laser.has_value());
  EXPECT_NEAR(r->sim.rear_laser->vehicle_from_laser.theta, M_PI, 1e-12);
  EXPECT_EQ(r->sim.rear_laser->beams, 271);

  auto run = runScenarioFile(scenarioFile("bisnav_bad_drv.yaml", "  driver: {type: teleport}\n"), RunOptions{});
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.error().message.find("teleport"), std::string::npos) << run.error().message;
}

TEST(SimConfig, ManualDriverDrivesAShortRoute) {
  const std::string dir = std::filesystem::current_path().string();
  const std::string f = writeTemp("bisnav_short.yaml",
                                  "scenario:\n  world: " + dir + "/config/worlds/carpark.yaml\n  vehicle: " + dir +
                                      "/config/vehicle/cycab.yaml\n  duration: 120\n  start: {x: 5, y: 9.5, theta_deg: 0}\n"
                                      "  driver: {type: manual, speed: 1.5, route: [[5, 9.5], [40, 9.5], [50, 15], [50, 25]]}\n");
  auto m = runScenarioFile(f, RunOptions{});
  ASSERT_TRUE(m.ok()) << m.error().toString();
  EXPECT_TRUE((*m)["reached"].get<bool>());
  EXPECT_EQ((*m)["end_reason"], "driver_finished");
  EXPECT_EQ((*m)["collisions"]["static"], 0);
  EXPECT_LT((*m)["max_cross_track_m"].get<double>(), 1.5);
  EXPECT_NEAR((*m)["distance_m"].get<double>(), 35.0 + std::hypot(10.0, 5.5) + 10.0, 3.0);
}

}  // namespace
}  // namespace bisnav
