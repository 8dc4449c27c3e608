// Planner in the default car park (issue 5 target: 5 cm map, typical goal across the park, p50 <=
// 200 ms), against OMPL's Reeds-Shepp baseline on the same map, footprint and checker, in the same
// process. The map is the car park's ground truth rasterised at 5 cm, or the obstacle map of a
// mapping run when BISNAV_BENCH_MAP names a .bnmap file (e.g. the one `bisnav sim run
// config/scenarios/carpark_slam_mapping.yaml --save-map` writes).
// Counters: p50_ms / p90_ms / max_ms over the problems (wall time of plan()), solved, and the same
// for the baseline; ratio_p50 = bisnav p50 / baseline p50.
//   build/bin/bench_plan --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "navigation/mapping/distance_field.hpp"
#include "navigation/planning/planner.hpp"
#include "navigation/planning/rs_baseline.hpp"
#include "server/runtime/map_store.hpp"
#include "server/runtime/vehicle_config.hpp"
#include "server/runtime/world_config.hpp"

namespace bisnav {
namespace {

bool insidePolygon(const std::vector<Vec2>& poly, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

// Ground truth of a simulated world at `res`: cells whose centre lies in a polygon or a cylinder.
OccupancyGrid rasterise(const sim::WorldSpec& w, double res) {
  Vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& p : w.polygons)
    for (const Vec2& v : p.points) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  OccupancyGrid g;
  g.geometry.resolution = res;
  g.geometry.origin = lo - Vec2(1.0, 1.0);
  g.geometry.width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2.0) / res));
  g.geometry.height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2.0) / res));
  g.cells.assign(g.geometry.cells(), OccupancyGrid::kFree);
  auto mark = [&](const Vec2& a, const Vec2& b, auto&& inside) {
    for (int r = std::max(0, g.geometry.row(a.y())); r <= std::min(g.geometry.height - 1, g.geometry.row(b.y())); ++r)
      for (int c = std::max(0, g.geometry.col(a.x())); c <= std::min(g.geometry.width - 1, g.geometry.col(b.x())); ++c)
        if (inside(g.geometry.cellCentre(c, r))) g.cells[g.geometry.index(c, r)] = OccupancyGrid::kOccupied;
  };
  for (const auto& p : w.polygons) {
    Vec2 a(1e300, 1e300), b(-1e300, -1e300);
    for (const Vec2& v : p.points) a = a.cwiseMin(v), b = b.cwiseMax(v);
    mark(a, b, [&](const Vec2& q) { return insidePolygon(p.points, q); });
  }
  for (const auto& c : w.cylinders)
    mark(c.centre - Vec2(c.radius, c.radius), c.centre + Vec2(c.radius, c.radius),
         [&](const Vec2& q) { return (q - c.centre).norm() <= c.radius; });
  return g;
}

struct Problem {
  Pose2 start, goal;
};

// Typical goals across the park (lanes at y 9.5 / 26.5 / 43.5 / 60.5 / 77.5, aisles at x 5.5 / 50 /
// 94.5), one into an empty nose-in slot.
const std::vector<Problem>& problems() {
  static const std::vector<Problem> p = {
      {{5.5, 9.5, 0.0}, {70.0, 26.5, kPi}},
      {{20.0, 9.5, 0.0}, {30.0, 43.5, kPi}},
      {{94.5, 20.0, kPi / 2}, {20.0, 60.5, kPi}},
      {{50.0, 30.0, kPi / 2}, {80.0, 77.5, 0.0}},
      {{30.0, 77.5, kPi}, {70.0, 9.5, 0.0}},
      {{5.5, 40.0, -kPi / 2}, {94.5, 50.0, kPi / 2}},
      {{60.0, 43.5, 0.0}, {60.0, 60.5, kPi}},
      {{5.5, 9.5, 0.0}, {14.9, 20.85, -kPi / 2}},  // slot B_n_w #1, nose-in from lane 26.5
  };
  return p;
}

struct Setup {
  std::shared_ptr<const VehicleModel> model;
  std::shared_ptr<const DistanceField> field;
  PlannerOptions options;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup out;
    auto vp = loadVehicleFile("config/vehicle/cycab.yaml");
    if (!vp.ok()) throw std::runtime_error(vp.error().toString());
    out.model = VehicleModel::create(*vp).value();
    OccupancyGrid grid;
    if (const char* m = std::getenv("BISNAV_BENCH_MAP")) {
      auto sm = loadMapFile(m);
      if (!sm.ok()) throw std::runtime_error(sm.error().toString());
      grid = std::move(sm->obstacles);
    } else {
      auto w = loadWorldFile("config/worlds/carpark.yaml");
      if (!w.ok()) throw std::runtime_error(w.error().toString());
      grid = rasterise(*w, 0.05);
    }
    out.field = std::make_shared<const DistanceField>(buildDistanceField(grid));
    // As bisnavd plans (server/runtime/app_planner.cpp): half speed limits, 0.15 m margin.
    const VehicleLimits& l = vp->limits;
    out.options.budget_s = 5.0;
    out.options.safety_margin_m = 0.15;
    out.options.v_max = 0.5 * l.v_max, out.options.a_max = 0.5 * l.a_max, out.options.phi_rate_max = 0.8 * l.phi_rate_max;
    return out;
  }();
  return s;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

void BM_PlanCarPark(benchmark::State& state) {
  const Setup& s = setup();
  const Planner planner(s.model, s.field, s.options);
  std::vector<double> t_b, t_o;
  int solved_b = 0, solved_o = 0, runs = 0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    for (const Problem& p : problems()) {
      PlanRequest rq;
      rq.start = {p.start.x, p.start.y, p.start.theta, 0.0, 0.0};
      rq.goal = p.goal;
      rq.seed = seed;
      const PlanResult b = planner.plan(rq);
      state.PauseTiming();
      const PlanResult o = planReedsSheppBaseline(s.model, s.field, s.options, rq);
      state.ResumeTiming();
      t_b.push_back(b.time_ms);
      t_o.push_back(o.time_ms);
      solved_b += b.status == PlanStatus::kExact;
      solved_o += o.status == PlanStatus::kExact;
      ++runs;
    }
    ++seed;
  }
  state.counters["problems"] = runs;
  state.counters["solved"] = solved_b;
  state.counters["p50_ms"] = percentile(t_b, 0.5);
  state.counters["p90_ms"] = percentile(t_b, 0.9);
  state.counters["max_ms"] = percentile(t_b, 1.0);
  state.counters["baseline_solved"] = solved_o;
  state.counters["baseline_p50_ms"] = percentile(t_o, 0.5);
  state.counters["ratio_p50"] = percentile(t_o, 0.5) > 0 ? percentile(t_b, 0.5) / percentile(t_o, 0.5) : 0.0;
}
BENCHMARK(BM_PlanCarPark)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace bisnav

BENCHMARK_MAIN();
