// Flat-map lookup and model step (issue "Foundation": targets <= 100 ns and <= 200 ns per op).
// Baselines in the same process: the direct adaptive-quadrature evaluation the table replaces.
#include <benchmark/benchmark.h>

#include "navigation/kinematics/vehicle_model.hpp"

namespace {

std::shared_ptr<const bisnav::VehicleModel> model(double k) {
  bisnav::VehicleParams p = bisnav::cycabDefaults();
  p.coupling.k = k;
  p.limits.phi_max = 0.5;
  return *bisnav::VehicleModel::create(p);
}

// Sweeps phi over [-0.45, 0.45] so that the table lookups are not all served from one cache line.
void flatLookup(benchmark::State& st, double k) {
  auto m = model(k);
  double phi = -0.45, acc = 0.0;
  for (auto _ : st) {
    acc += m->flat(phi).kappa;
    phi += 0.0007;
    if (phi > 0.45) phi = -0.45;
  }
  benchmark::DoNotOptimize(acc);
}
void BM_FlatLookupGeneral(benchmark::State& st) { flatLookup(st, -0.5); }     // table
void BM_FlatLookupSymmetric(benchmark::State& st) { flatLookup(st, -1.0); }   // closed form
BENCHMARK(BM_FlatLookupGeneral);
BENCHMARK(BM_FlatLookupSymmetric);

void BM_FlatExactQuadrature(benchmark::State& st) {  // the baseline the table replaces
  auto m = model(-0.5);
  double phi = 0.01, acc = 0.0;
  for (auto _ : st) {
    acc += m->flatExact(phi).kappa;
    phi += 0.0007;
    if (phi > 0.45) phi = 0.01;
  }
  benchmark::DoNotOptimize(acc);
}
BENCHMARK(BM_FlatExactQuadrature);

void BM_PhiFromKappa(benchmark::State& st) {
  auto m = model(-0.5);
  double kappa = -0.5, acc = 0.0;
  for (auto _ : st) {
    acc += m->phiFromKappa(kappa);
    kappa += 0.0011;
    if (kappa > 0.5) kappa = -0.5;
  }
  benchmark::DoNotOptimize(acc);
}
BENCHMARK(BM_PhiFromKappa);

void BM_ModelStep(benchmark::State& st) {
  auto m = model(st.range(0) == 0 ? -1.0 : -0.5);
  bisnav::VehicleState s{0, 0, 0, 0.1, 1.0};
  double phi_dot = 0.2;
  for (auto _ : st) {
    s = m->step(s, 1.5, phi_dot, 0.05);  // one 50 ms control period
    if (s.phi > 0.4) phi_dot = -0.2;
    if (s.phi < -0.4) phi_dot = 0.2;
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ModelStep)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
