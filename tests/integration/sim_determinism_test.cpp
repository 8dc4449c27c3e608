// Scenario runs are deterministic: the same seed gives a byte-identical log, another seed a
// different one (noise streams really depend on the seed). Also checks the log structure.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "server/runtime/scenario_runner.hpp"

namespace bisnav {
namespace {

std::string runLog(const std::string& file, std::uint64_t seed, double duration, nlohmann::json* metrics = nullptr,
                   bool rear_laser = false) {
  auto sc = loadScenarioFile(file);
  EXPECT_TRUE(sc.ok()) << sc.error().toString();
  sc->duration = duration;
  if (rear_laser) sc->sim.rear_laser = sim::rearBumperLaser(-0.35);
  std::ostringstream log;
  RunOptions opt;
  opt.seed = seed;
  opt.seed_given = true;
  opt.log = &log;
  auto m = runScenario(*sc, opt);
  EXPECT_TRUE(m.ok()) << m.error().toString();
  if (metrics) *metrics = *m;
  return log.str();
}

TEST(SimDeterminism, ASecondLaserScansOnItsOwnAndLeavesTheFrontLasersStreamAlone) {
  // The manual driver ignores scans: with a rear laser the logged run (front scans included) is the same
  // up to the end line (whose metrics count the rear scans).
  nlohmann::json with, without;
  const std::string a = runLog("config/scenarios/aggressive_pedestrians.yaml", 5, 20.0, &with, true);
  const std::string b = runLog("config/scenarios/aggressive_pedestrians.yaml", 5, 20.0, &without, false);
  const auto body = [](const std::string& log) { return log.substr(0, log.rfind('\n', log.size() - 2)); };
  ASSERT_NE(body(a).find("\"type\":\"scan\""), std::string::npos);
  EXPECT_TRUE(body(a) == body(b)) << "the rear laser changed the front laser's scans or the run";
  EXPECT_EQ(without["rear_scans"], 0);
  EXPECT_NEAR(with["rear_scans"].get<double>(), 20.0 / 0.1, 2.0);
  EXPECT_EQ(with["scans"], without["scans"]);
}

TEST(SimDeterminism, SameSeedSameLogAggressivePedestrians) {
  nlohmann::json m;
  const std::string a = runLog("config/scenarios/aggressive_pedestrians.yaml", 5, 60.0, &m);
  const std::string b = runLog("config/scenarios/aggressive_pedestrians.yaml", 5, 60.0);
  const std::string c = runLog("config/scenarios/aggressive_pedestrians.yaml", 6, 60.0);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "same seed gave different logs";
  EXPECT_FALSE(a == c) << "different seeds gave identical logs";
  // Structure: header, ticks, scans every 140 ms, end line; 50 pedestrians per tick.
  std::istringstream in(a);
  std::string line;
  int ticks = 0, scans = 0;
  bool end = false;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "tick") {
      ++ticks;
      EXPECT_EQ(j["peds"].size(), 50u);
    }
    if (j["type"] == "scan") {
      ++scans;
      EXPECT_EQ(j["ranges_mm"].size(), 361u);
    }
    if (j["type"] == "end") {
      end = true;
      EXPECT_FALSE(j.contains("wall_time_s"));
    }
  }
  EXPECT_TRUE(end);
  EXPECT_EQ(ticks, m["ticks"].get<int>() + (m["end_reason"] == "driver_finished" ? 1 : 0));
  EXPECT_NEAR(scans, 60.0 / 0.14, 1.5);
}

TEST(SimDeterminism, SameSeedSameLogReplayCrowd) {
  if (!std::filesystem::exists("../shared")) GTEST_SKIP() << "../shared is absent (public test data)";
  const std::string a = runLog("config/scenarios/crowd_eth_replay.yaml", 2, 40.0);
  const std::string b = runLog("config/scenarios/crowd_eth_replay.yaml", 2, 40.0);
  EXPECT_TRUE(a == b);
  EXPECT_NE(a.find("\"peds\":[["), std::string::npos);  // replayed pedestrians are present
}

}  // namespace
}  // namespace bisnav
