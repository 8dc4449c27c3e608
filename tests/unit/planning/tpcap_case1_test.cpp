// TPCAP case 1 solved by the planner (issue 5 tests), with config/vehicle/tpcap_car.yaml, as
// `bisnav plan bench --tpcap` does it. Needs ../shared/data (skips clearly when absent).
#include <gtest/gtest.h>

#include <filesystem>

#include "navigation/mapping/distance_field.hpp"
#include "navigation/planning/planner.hpp"
#include "server/runtime/grid_io.hpp"
#include "server/runtime/vehicle_config.hpp"

namespace bisnav {
namespace {

TEST(PlannerTpcap, Case1Solved) {
  const std::string path = "../shared/data/tpcap_parking/Case1.csv";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "../shared/data absent: " << path << " not found";
  auto params = loadVehicleFile("config/vehicle/tpcap_car.yaml");
  ASSERT_TRUE(params.ok()) << params.error().toString();
  auto model = VehicleModel::create(params.value());
  ASSERT_TRUE(model.ok());
  auto tc = readTpcapCase(path);
  ASSERT_TRUE(tc.ok()) << tc.error().toString();
  auto field = std::make_shared<const DistanceField>(buildDistanceField(tc->grid));
  PlannerOptions o;
  Planner planner(model.value(), field, o);
  PlanRequest rq;
  rq.start = {tc->start.x, tc->start.y, tc->start.theta, 0.0, 0.0};
  rq.goal = tc->goal;
  rq.seed = 1;
  rq.budget_s = 10.0;  // hard stop only; the stages are iteration-budgeted
  const PlanResult r = planner.plan(rq);
  ASSERT_EQ(r.status, PlanStatus::kExact) << r.message;
  EXPECT_EQ(r.max_curvature_jump, 0.0);
  const auto& last = r.trajectory.samples.back().state;
  EXPECT_NEAR(last.x, tc->goal.x, 1e-6);
  EXPECT_NEAR(last.y, tc->goal.y, 1e-6);
  for (const auto& s : r.trajectory.samples) EXPECT_GE(planner.checker().clearance(s.state.pose()), -1e-9);
}

}  // namespace
}  // namespace bisnav
