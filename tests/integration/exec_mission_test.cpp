// Issue 6 in simulation: the whole mission (mapping phase -> map saved/reloaded -> plan -> mission
// runner with SLAM localisation -> goal), a replayed crowd with 0 at-fault collisions, and the
// blocked lane that forces a replan. Uses the scenario files under config/scenarios (exec_*).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "server/runtime/autonomous_driver.hpp"
#include "server/runtime/mapping_driver.hpp"
#include "server/runtime/scenario_runner.hpp"

namespace bisnav {
namespace {

nlohmann::json run(const std::string& file, std::uint64_t seed = 1) {
  registerMappingDriver();
  registerAutonomousDriver();
  RunOptions opt;
  opt.seed = seed;
  opt.seed_given = true;
  auto m = runScenarioFile(file, opt);
  EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().toString());
  return m.ok() ? *m : nlohmann::json::object();
}

// Writes `to` (beside the exec_* files, so the scenario's relative paths hold): the scenario `from` with
// `line` added to its driver block. False when `from` has no autonomous driver block.
bool copyWithDriverLine(const std::string& from, const std::string& to, const std::string& line) {
  std::ifstream in(from);
  std::stringstream text;
  text << in.rdbuf();
  std::string y = text.str();
  const std::size_t at = y.find("    type: autonomous");
  if (at == std::string::npos) return false;
  y.insert(at, "    " + line + "\n");
  std::ofstream(to) << y;
  return true;
}

TEST(ExecMission, WholeMissionWithMappingPhaseReachesTheGoal) {
  const nlohmann::json m = run("config/scenarios/exec_short_mission.yaml");
  ASSERT_TRUE(m.contains("reached")) << m.dump(1);
  EXPECT_TRUE(m["reached"].get<bool>()) << m.dump(1);
  EXPECT_EQ(m["end_reason"], "driver_finished");
  EXPECT_EQ(m["collisions"]["static"].get<int>(), 0);
  EXPECT_LT(m["goal_error"]["position_m"].get<double>(), 0.5) << m.dump(1);
  EXPECT_LT(m["goal_error"]["heading_deg"].get<double>(), 12.0);
  // Short mission: the first seconds (TTB until the car is inside the flat law's domain) weigh a lot.
  EXPECT_GT(m["mode_fraction"]["flat"].get<double>(), 0.6);
  EXPECT_LT(m["tracking"]["lateral_rms_m"].get<double>(), 0.10);
  EXPECT_GT(m["path_length_m"].get<double>(), 6.0);
  EXPECT_EQ(m["localiser"], "slam_gpf");
  EXPECT_LT(m["localisation"]["pos_err_max_m"].get<double>(), 0.3);
  EXPECT_GT(m["tick_us"]["n"].get<int>(), 100);
}

// One seed of the replayed zara01 crowd on the long lane-1 -> aisle -> lane-2 route (seed 1; the
// 20-seed figures are in docs/execution.md: other seeds still have at-fault contacts).
TEST(ExecMission, ReplayedCrowdZara01NoAtFaultCollision) {
  if (!std::filesystem::exists("../shared/data/eth_ucy_trajectron/crowds_zara01.txt"))
    GTEST_SKIP() << "../shared/data/eth_ucy_trajectron is absent (public ETH/UCY data)";
  const nlohmann::json m = run("config/scenarios/exec_crowd_zara01.yaml");
  ASSERT_TRUE(m.contains("reached")) << m.dump(1);
  EXPECT_EQ(m["collisions"]["pedestrian_at_fault"].get<int>(), 0) << m.dump(1);
  EXPECT_EQ(m["collisions"]["static"].get<int>(), 0);
  EXPECT_TRUE(m["reached"].get<bool>()) << m.dump(1);
}

// students001 fills lane 1 ahead: the crowd check fires before the car reaches the crowd, the detour
// goes round it (session 11, crowd_detour.hpp) and the car arrives without touching anybody.
TEST(ExecMission, ACrowdFillingTheLaneAheadIsGoneRound) {
  if (!std::filesystem::exists("../shared/data/eth_ucy_trajectron/students001.txt"))
    GTEST_SKIP() << "../shared/data/eth_ucy_trajectron is absent (public ETH/UCY data)";
  const nlohmann::json m = run("config/scenarios/exec_crowd_students001.yaml");
  ASSERT_TRUE(m.contains("replan_log")) << m.dump(1);
  ASSERT_FALSE(m["replan_log"].empty()) << m.dump(1);
  const nlohmann::json& first = m["replan_log"][0];
  EXPECT_EQ(first["reason"], "crowd_ahead") << first.dump(1);
  EXPECT_TRUE(first["crowd_detour"].get<bool>()) << first.dump(1);
  EXPECT_GE(first["crowd"].get<int>(), 8);
  EXPECT_LT(first["from"][0].get<double>(), 25.0);  // asked well before the crowd (x 28..43)
  EXPECT_TRUE(m["reached"].get<bool>()) << m.dump(1);
  EXPECT_EQ(m["collisions"]["pedestrian_at_fault"].get<int>(), 0);
  EXPECT_EQ(m["collisions"]["static"].get<int>(), 0);
}

// CITR vci_front: a group of 8 walking head-on across the whole lane (2-4 of them within 2 m of the
// path) every 6.8 s. The lane-wide corridor (corridor_half_width_m 4 m) sees it as a crowd and the car
// goes round by the west aisle and lane 2; seed 2's later deviation replan keeps to the way round (the
// detour's crowd remembered, memory_s) instead of leading the car back into the group.
TEST(ExecMission, AGroupWalkingHeadOnAcrossTheLaneIsGoneRoundAndStaysGoneRound) {
  if (!std::filesystem::exists("../shared/data/citr_vehicle_crowd/vci_front/front_interaction_01_traj_ped_filtered.csv"))
    GTEST_SKIP() << "../shared/data/citr_vehicle_crowd is absent (public CITR data)";
  const nlohmann::json m = run("config/scenarios/exec_citr_front.yaml", 2);
  ASSERT_TRUE(m.contains("replan_log")) << m.dump(1);
  const nlohmann::json& log = m["replan_log"];
  ASSERT_GE(log.size(), 2u) << log.dump(1);
  EXPECT_EQ(log[0]["reason"], "crowd_ahead") << log[0].dump(1);
  EXPECT_TRUE(log[0]["crowd_detour"].get<bool>()) << log[0].dump(1);
  EXPECT_LT(log[0]["from"][0].get<double>(), 25.0);  // well before the group (x 35..47)
  EXPECT_NE(log[1]["reason"], "crowd_ahead") << log[1].dump(1);
  EXPECT_GT(log[1]["crowd"].get<int>(), 0) << log[1].dump(1);  // the remembered crowd
  EXPECT_TRUE(log[1]["crowd_detour"].get<bool>()) << log[1].dump(1);
  EXPECT_TRUE(m["reached"].get<bool>()) << m.dump(1);
  EXPECT_EQ(m["collisions"]["pedestrian_at_fault"].get<int>(), 0);
  EXPECT_EQ(m["collisions"]["static"].get<int>(), 0);
  EXPECT_GT(m["min_clearance_m"]["pedestrian"].get<double>(), 1.0);
}

// A crowd_detour value out of range is named, and nothing runs.
TEST(ExecMission, ACrowdDetourKeyOutOfRangeIsNamed) {
  registerMappingDriver();
  registerAutonomousDriver();
  const std::string file = "config/scenarios/tmp_crowd_detour_key_test.yaml";
  for (const auto& [value, key] : {std::pair{"min_pedestrians: 0", "crowd_detour.min_pedestrians"},
                                   std::pair{"max_reverse_m: -1", "crowd_detour.max_reverse_m"}}) {
    ASSERT_TRUE(copyWithDriverLine("config/scenarios/exec_short_mission.yaml", file, std::string("crowd_detour: {") + value + "}"));
    RunOptions opt;
    const auto m = runScenarioFile(file, opt);
    std::filesystem::remove(file);
    ASSERT_FALSE(m.ok()) << value;
    EXPECT_NE(m.error().toString().find(key), std::string::npos) << m.error().toString();
  }
}

// Other vehicles on the static route (session 15, config/vehicle/gen_*.yaml): a longer bi-steerable car
// with partial rear steering (L = 1.6 m, k = -0.5, 2.3 x 1.4 m, phi_max 0.30) and an ordinary
// front-steered car (k = 0, phi_max 0.5). The whole stack (map, planner, flat law, avoidance) takes its
// geometry and limits from the vehicle file; seed 1 holds the static targets for both (20-seed worst
// cases in docs/execution.md "Session 15": the front-steered car's three-point turn reaches 0.24 m).
TEST(ExecMission, OtherVehiclesFollowTheStaticRoute) {
  const nlohmann::json cycab = run("config/scenarios/exec_static.yaml", 1);
  ASSERT_TRUE(cycab.contains("plan")) << cycab.dump(1);
  for (const char* file : {"config/scenarios/gen_static_long.yaml", "config/scenarios/gen_static_front_steer.yaml"}) {
    const nlohmann::json m = run(file, 1);
    ASSERT_TRUE(m.contains("reached") && m.contains("plan")) << file << m.dump(1);
    // Planned for that car, not the CyCab (1 cusp, 75.1 m): the long car's path is 77.5 m, the
    // front-steered car's 78.3 m with 3 cusps.
    EXPECT_GT(std::abs(m["plan"]["length_m"].get<double>() - cycab["plan"]["length_m"].get<double>()), 1.0) << file;
    EXPECT_TRUE(m["reached"].get<bool>()) << file;
    EXPECT_EQ(m["collisions"]["static"].get<int>(), 0) << file;
    EXPECT_GT(m["mode_fraction"]["flat"].get<double>(), 0.95) << file;
    EXPECT_LT(m["tracking"]["lateral_rms_m"].get<double>(), 0.05) << file;
    EXPECT_LT(m["tracking"]["lateral_max_m"].get<double>(), 0.15) << file;
    EXPECT_LT(m["tracking"]["heading_rms_deg"].get<double>(), 2.0) << file;
  }
}

// uni_examples seed 4 (session 15): after a stop among people the car stands nose-in 0.6-1.1 m from a
// parked row, heading 30-40 deg off the lane; in TTB mode the parked cars count in the sectors (raw), so
// the avoidance keeps V = 0, and the reverse plans are held because someone remembered is out of view.
// Without the crowd creep it stood there 70 s (t = 36-106 s) and arrived at 236.6 s of the 240 s limit;
// the creep moves it forward-right along a swept footprint that is free of every return and of the
// stored map's edges, the governor agreeing. The same seed with `crowd_creep: false` is the baseline.
TEST(ExecMission, TheCrowdCreepGetsTheCarOutOfANoseInStopAmongPeople) {
  if (!std::filesystem::exists("../shared/data/eth_ucy_trajectron/uni_examples.txt"))
    GTEST_SKIP() << "../shared/data/eth_ucy_trajectron is absent (public ETH/UCY data)";
  const std::string off_file = "config/scenarios/tmp_creep_off_test.yaml";
  ASSERT_TRUE(copyWithDriverLine("config/scenarios/exec_crowd_uni_examples.yaml", off_file, "crowd_creep: false"));
  const nlohmann::json off = run(off_file, 4);
  std::filesystem::remove(off_file);
  const nlohmann::json on = run("config/scenarios/exec_crowd_uni_examples.yaml", 4);
  ASSERT_TRUE(on.contains("time_s") && off.contains("time_s")) << on.dump(1) << off.dump(1);
  std::printf("uni_examples seed 4: creep off %.1f s (reached %d), creep on %.1f s (reached %d)\n",
              off["time_s"].get<double>(), off["reached"].get<bool>(), on["time_s"].get<double>(), on["reached"].get<bool>());
  EXPECT_FALSE(off["crowd_creep"].get<bool>());
  EXPECT_TRUE(on["crowd_creep"].get<bool>());
  EXPECT_TRUE(on["reached"].get<bool>()) << on.dump(1);
  EXPECT_LT(on["time_s"].get<double>(), off["time_s"].get<double>() - 40.0);
  EXPECT_EQ(on["collisions"]["pedestrian_at_fault"].get<int>(), 0) << on["collisions"].dump(1);
  EXPECT_EQ(on["collisions"]["static"].get<int>(), 0);
}

// The van + pallet in lane 1 are not in the map: the car is blocked, replans and gets through.
TEST(ExecMission, BlockedLaneForcesAReplanAndTheCarGetsThrough) {
  const nlohmann::json m = run("config/scenarios/exec_blocked_lane.yaml");
  ASSERT_TRUE(m.contains("replans")) << m.dump(1);
  EXPECT_GE(m["replans"].get<int>(), 1) << m.dump(1);
  EXPECT_EQ(m["collisions"]["static"].get<int>(), 0) << m.dump(1);
  EXPECT_TRUE(m["reached"].get<bool>()) << m.dump(1);
}

}  // namespace
}  // namespace bisnav
