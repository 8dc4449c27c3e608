// Control tick of the mission runner (everything but the laser driver): sectors + tracks from a
// 361-beam scan, selector, flat law / TTB, Bayesian avoidance on the full 241 x 141 grid, limiter,
// telemetry publication. Target (issue 6): p99 <= 1 ms on the 2-core reference machine.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "navigation/kinematics/vehicle_model.hpp"
#include "server/runtime/mission_runner.hpp"

namespace {

using namespace bisnav;

void BM_MissionTick(benchmark::State& state) {
  auto model = VehicleModel::create(cycabDefaults()).value();
  Trajectory tr;
  tr.dt = 0.05;
  for (int i = 0; i <= 2000; ++i) {  // straight line at 1.5 m/s
    TrajectorySample s;
    s.t = i * 0.05;
    s.y = Vec2(1.5 * s.t, 0.0);
    s.dy = Vec2(1.5, 0.0);
    s.state.x = s.y.x() - 0.6;
    s.state.v = 1.5;
    tr.samples.push_back(s);
  }
  ManualClock clock;
  MissionRunnerOptions opt;
  opt.goal = Pose2{2999.4, 0.0, 0.0};
  opt.publish_distribution = state.range(0) != 0;
  MissionRunner runner(model, std::make_unique<OdometryLocaliser>(Pose2{}), opt, clock);
  runner.offerTrajectory(std::make_shared<Trajectory>(tr));
  LaserScan scan;
  scan.angle_min = -M_PI / 2;
  scan.angle_increment = M_PI / 360;
  scan.ranges.assign(361, 20.0f);
  for (int i = 150; i < 160; ++i) scan.ranges[static_cast<std::size_t>(i)] = 3.0f;  // a pedestrian
  OdometrySample odo;
  OdometryPose pose;
  double t = 0.0;
  for (auto _ : state) {
    t += 0.05;
    clock.set(t);
    odo.stamp = t;
    odo.v_rear_left = odo.v_rear_right = 1.5;
    scan.stamp = t;
    pose.odom_from_vehicle = Pose2{1.5 * t - 0.6, 0.0, 0.0};
    benchmark::DoNotOptimize(runner.tick(0.05, odo, pose, &scan));
  }
}
BENCHMARK(BM_MissionTick)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
