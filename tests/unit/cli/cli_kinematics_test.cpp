// Runs the real `bisnav` executable: JSON output and exit codes for bad arguments.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/unit/cli/cli_run.hpp"

namespace bisnav {
namespace {

using test::CliRun;
using test::runCli;

TEST(CliKinematics, FlatJsonMatchesTechNotes) {
  const CliRun r = runCli("kinematics flat --L 1.2 --k -0.5 --phi 0.3 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["P"].get<double>(), -0.818131043, 1e-8);
  EXPECT_NEAR(j["Q"].get<double>(), 3.3265e-5, 1e-8);
  EXPECT_NEAR(j["gamma"].get<double>(), -4.602112e-3, 1e-8);
  EXPECT_NEAR(j["kappa"].get<double>(), 0.383727058, 1e-8);
  EXPECT_NEAR(j["icr"][0].get<double>(), 0.393862105265, 1e-8);
  EXPECT_NEAR(j["icr"][1].get<double>(), 2.60602466007, 1e-8);
}

TEST(CliKinematics, VehicleFile) {
  const CliRun r = runCli("kinematics flat --vehicle config/vehicle/cycab.yaml --phi 0.3 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["kappa"].get<double>(), 0.515560416, 1e-8);
  EXPECT_NEAR(j["P"].get<double>(), -0.6, 1e-12);
}

TEST(CliKinematics, BadArgumentsExitTwoWithOneLineReason) {
  for (const char* args : {"kinematics flat --L 1.2 --k 1 --phi 0.1 --json",
                           "kinematics flat --L 1.2 --phi 0.1 --json",
                           "kinematics flat --L 1.2 --k -1 --json",
                           "kinematics flat --vehicle config/vehicle/cycab.yaml --phi 0.5 --json",
                           "kinematics flat --L abc --k -1 --phi 0.1",
                           "kinematics flat --L 1.2 --k -1 --phi 0.1 --bogus 3",
                           "kinematics nope", "no-such-command"}) {
    const CliRun r = runCli(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  }
}

TEST(CliKinematics, Version) {
  const CliRun r = runCli("--version");
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.rfind("bisnav ", 0), 0u);
}

}  // namespace
}  // namespace bisnav
