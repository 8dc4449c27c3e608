// Runs the real `bisnav avoid`: the tech-notes §3 vector through the CLI, the grid's shape, and bad
// arguments (exit 2, one line naming what is wrong).
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/unit/cli/cli_run.hpp"

namespace bisnav {
namespace {

using test::CliRun;
using test::runCli;

TEST(CliAvoid, TechNotesVectorAndGrid) {
  // Tech-notes §3, "3.0 m sector 5": mixture argmax (1.375, -0.180) within one grid cell.
  const CliRun r = runCli("avoid --sectors 10,10,10,10,3,10,10,10 --desired 1.5,0 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["v"].get<double>(), 1.375, 0.0125 + 1e-9);
  EXPECT_NEAR(j["phi"].get<double>(), -0.180, 0.005 + 1e-9);
  EXPECT_EQ(j["fusion"], "mixture");
  EXPECT_EQ(j["sub_models"].size(), 8u);
  const auto& g = j["grid"];
  ASSERT_EQ(g["values"].size(), g["v_cells"].get<std::size_t>());
  double peak = 0.0;
  for (const auto& row : g["values"]) {
    ASSERT_EQ(row.size(), g["phi_cells"].get<std::size_t>());
    for (const auto& x : row) peak = std::max(peak, x.get<double>());
  }
  EXPECT_DOUBLE_EQ(peak, 1.0);  // normalised to max 1
}

TEST(CliAvoid, VehicleFileSetsTheGridRange) {
  const CliRun r = runCli("avoid --sectors 10,10,10,10,10,10,10,10 --desired 1,0.2 --vehicle config/vehicle/cycab.yaml --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["v"].get<double>(), 1.0, 0.0125 + 1e-9);
  EXPECT_NEAR(j["phi"].get<double>(), 0.2, 0.005 + 1e-9);
  EXPECT_GT(j["grid"]["phi_max"].get<double>(), 0.2);
}

TEST(CliAvoid, BadArgumentsExitTwoWithOneLineReason) {
  struct Bad {
    const char* args;
    const char* names;  // the reason must name this
  };
  for (const Bad& b : {Bad{"avoid --sectors 5,5,x,5 --desired 1,0", "--sectors"},
                       Bad{"avoid --sectors 5,5,-1,5 --desired 1,0", "--sectors"},
                       Bad{"avoid --sectors 5,5,5,5 --desired 1", "--desired"},
                       Bad{"avoid --sectors 5,5,5,5 --desired 1,9", "phi"},
                       Bad{"avoid --sectors 5,5,5,5 --desired 7,0", "v ="},
                       Bad{"avoid --sectors 5,5,5,5 --desired -3,0", "v ="},
                       Bad{"avoid --sectors 5,5,5,5 --desired 1,0.5 --vehicle config/vehicle/cycab.yaml", "phi"},
                       Bad{"avoid --sectors 5,5,5,5 --desired 1,0 --bogus 1", "bogus"}}) {
    const CliRun r = runCli(b.args);
    EXPECT_EQ(r.code, 2) << b.args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << b.args << "\n" << r.out;
    EXPECT_NE(r.out.find(b.names), std::string::npos) << b.args << "\n" << r.out;
  }
}

}  // namespace
}  // namespace bisnav
