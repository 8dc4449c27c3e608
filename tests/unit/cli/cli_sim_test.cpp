// Runs the real `bisnav sim run` with the replay options (--replay-walk, --spawn-clearance), --rear-laser, --duration and --vehicle on a
// one-pedestrian scenario written here, and their bad values (exit 2, one line naming the option).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/unit/cli/cli_run.hpp"

namespace bisnav {
namespace {

using test::CliRun;
using test::runCli;

// The car starts at (5, 9.5) facing east (front bumper x = 6.55) and creeps (0.1 m/s); one pedestrian (radius
// 0.25) walks east 1 m/s from (8, 9.5), his first sample at t = 1 s: as recorded he appears about 1.1 m
// from the footprint; with a 3 s walk-in he is already at (7, 9.5) when the run starts, 0.2 m from it.
std::string scenario() {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string peds = (dir / "bisnav_cli_sim_peds.txt").string();
  std::ofstream(peds) << "0 1 8 9.5\n25 1 9 9.5\n50 1 10 9.5\n";
  const std::string cwd = std::filesystem::current_path().string();
  const std::string f = (dir / "bisnav_cli_sim.yaml").string();
  std::ofstream(f) << "scenario:\n  world: " << cwd << "/config/worlds/carpark.yaml\n  vehicle: " << cwd
                   << "/config/vehicle/cycab.yaml\n  duration: 4\n  start: {x: 5, y: 9.5, theta_deg: 0}\n"
                   << "  pedestrians:\n    replay:\n      - {format: eth_ucy, file: " << peds
                   << ", seconds_per_frame: 0.04, time_offset: 1}\n"
                   << "  driver: {type: manual, speed: 0.1, route: [[5, 9.5], [9, 9.5]]}\n";
  return f;
}

int leftOut(const std::string& options) {
  const CliRun r = runCli("sim run " + scenario() + " --json " + options);
  EXPECT_EQ(r.code, 0) << r.out;
  if (r.code != 0) return -1;
  return nlohmann::json::parse(r.out)["pedestrian_spawns_left_out"].get<int>();
}

TEST(CliSim, ReplayOptionsOverrideEveryReplayEntry) {
  EXPECT_EQ(leftOut(""), 0);
  EXPECT_EQ(leftOut("--spawn-clearance 0.5"), 0);                  // appears 1.1 m from the footprint
  EXPECT_EQ(leftOut("--spawn-clearance 0.5 --replay-walk 3"), 1);  // would appear 0.2 m from it
  EXPECT_EQ(leftOut("--spawn-clearance 2"), 1);
}

TEST(CliSim, RearLaserAddsASecondLasersScans) {
  for (const bool rear : {false, true}) {
    const CliRun r = runCli("sim run " + scenario() + " --json" + (rear ? " --rear-laser" : ""));
    ASSERT_EQ(r.code, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    if (rear) EXPECT_NEAR(j["rear_scans"].get<double>(), 4.0 / 0.1, 1.0);  // a scan every 0.1 s for 4 s
    else EXPECT_EQ(j["rear_scans"], 0);
  }
}

TEST(CliSim, DurationReplacesTheScenariosTimeLimit) {
  const CliRun r = runCli("sim run " + scenario() + " --json --duration 1.5");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NEAR(nlohmann::json::parse(r.out)["sim_time_s"].get<double>(), 1.5, 0.06);  // the file says 4 s
  const CliRun bad = runCli("sim batch " + scenario() + " --seeds 1 --duration 0");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("--duration must be in [0.1, 1e6] s"), std::string::npos) << bad.out;
}

// --vehicle runs the same scenario with another vehicle file: gen_cycab_long's front bumper is 0.4 m
// farther ahead of R (L 1.6 m + 0.35 m against 1.2 + 0.35), so the pedestrian who appears ahead of it is
// 0.4 m nearer its footprint. A file that does not load is named, exit 1.
TEST(CliSim, VehicleReplacesTheScenariosVehicleFile) {
  auto run = [&](const std::string& extra) {
    const CliRun r = runCli("sim run " + scenario() + " --json" + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  };
  const auto own = run("");
  const auto longer = run(" --vehicle config/vehicle/gen_cycab_long.yaml");
  ASSERT_FALSE(own.empty() || longer.empty());
  EXPECT_EQ(own["vehicle"], "cycab");
  EXPECT_EQ(longer["vehicle"], "gen_cycab_long");
  EXPECT_NEAR(own["min_clearance_m"]["pedestrian"].get<double>() - longer["min_clearance_m"]["pedestrian"].get<double>(),
              0.4, 0.05);
  const CliRun missing = runCli("sim batch " + scenario() + " --seeds 1 --vehicle config/vehicle/no_such_car.yaml");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("--vehicle"), std::string::npos) << missing.out;
  EXPECT_NE(missing.out.find("no_such_car.yaml"), std::string::npos) << missing.out;
}

TEST(CliSim, BadReplayOptionsNameTheOption) {
  const std::string f = scenario();
  CliRun r = runCli("sim run " + f + " --replay-walk -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--replay-walk must be in [0, 60]"), std::string::npos) << r.out;
  r = runCli("sim batch " + f + " --seeds 1 --spawn-clearance abc");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--spawn-clearance"), std::string::npos) << r.out;
  r = runCli("sim run config/scenarios/exec_static.yaml --replay-walk 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no replayed pedestrians"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace bisnav
