// Simulator costs: one 361-beam scan in the default car park (static world only, and with 50
// pedestrians), and one full 50 ms simulation step with 50 social-force pedestrians.
// Run: build/bin/bench_sim (from the repository root, it reads config/worlds/carpark.yaml).
#include <benchmark/benchmark.h>

#include <random>

#include "drivers/sim/laser.hpp"
#include "drivers/sim/simulation.hpp"
#include "drivers/sim/social_force.hpp"
#include "navigation/kinematics/vehicle_model.hpp"
#include "server/runtime/world_config.hpp"

namespace {

using namespace bisnav;

std::shared_ptr<const sim::World> carpark() {
  static std::shared_ptr<const sim::World> w = [] {
    auto spec = loadWorldFile("config/worlds/carpark.yaml");
    if (!spec) throw std::runtime_error(spec.error().toString());
    return *sim::World::create(*spec);
  }();
  return w;
}

// Laser poses along the lanes (where the car drives).
std::vector<Pose2> lanePoses() {
  std::vector<Pose2> out;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(5.0, 95.0), ua(-3.14, 3.14);
  const double lanes[] = {9.5, 26.5, 43.5, 60.5, 77.5};
  for (int i = 0; i < 64; ++i) out.push_back({ux(rng), lanes[i % 5], ua(rng)});
  return out;
}

std::vector<sim::Pedestrian> somePedestrians(int n) {
  std::vector<sim::Pedestrian> out;
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> ux(2.0, 98.0), uy(6.0, 30.0);
  for (int i = 0; i < n; ++i) {
    sim::Pedestrian p;
    p.id = i;
    p.position = Vec2(ux(rng), uy(rng));
    out.push_back(p);
  }
  return out;
}

void BM_ScanCarpark361(benchmark::State& state) {
  const auto world = carpark();
  sim::LaserConfig cfg;
  const sim::SimLaser laser(cfg, 1);
  const auto poses = lanePoses();
  const auto peds = somePedestrians(static_cast<int>(state.range(0)));
  std::vector<double> r, refl;
  std::size_t k = 0;
  for (auto _ : state) {
    laser.castExact(poses[k++ % poses.size()], *world, peds, &r, &refl);
    benchmark::DoNotOptimize(r.data());
  }
  state.SetLabel("361 beams, default car park, " + std::to_string(state.range(0)) + " pedestrians");
}
BENCHMARK(BM_ScanCarpark361)->Arg(0)->Arg(50);

void BM_SimulationStep50Pedestrians(benchmark::State& state) {
  const auto world = carpark();
  auto model = *VehicleModel::create(cycabDefaults());
  sim::SimulationConfig cfg;
  cfg.initial = VehicleState{5.0, 9.5, 0.0, 0.0, 0.0};
  sim::Simulation simulation(world, model, cfg);
  sim::SocialForceConfig sf;
  sf.count = 50;
  sf.region_min = Vec2(2.0, 6.0);
  sf.region_max = Vec2(98.0, 30.0);
  sf.aggressive_fraction = 0.3;
  simulation.addPedestrians(std::make_unique<sim::SocialForceCrowd>(sf, *world, 3));
  for (auto _ : state) {
    simulation.step(Command{1.0, 0.02 * std::sin(simulation.time())}, 0.05);
    benchmark::DoNotOptimize(simulation.trueState());
  }
  state.counters["realtime_factor"] =
      benchmark::Counter(0.05 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulationStep50Pedestrians);

}  // namespace

BENCHMARK_MAIN();
