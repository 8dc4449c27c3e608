// `bisnav plan ...` and `bisnav plan bench ...` (issue 5). JSON on stdout; usage errors exit 2.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "navigation/mapping/distance_field.hpp"
#include "navigation/planning/planner.hpp"
#include "navigation/planning/rs_baseline.hpp"
#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/runtime/grid_io.hpp"
#include "server/runtime/map_store.hpp"
#include "server/runtime/vehicle_config.hpp"

namespace bisnav::cli {
namespace {

using json = nlohmann::json;

std::shared_ptr<const VehicleModel> loadModel(const Args& a) {
  VehicleParams p = cycabDefaults();
  if (a.has("vehicle")) {
    auto r = loadVehicleFile(a.str("vehicle"));
    if (!r.ok()) throw std::runtime_error(r.error().toString());
    p = r.value();
  }
  auto m = VehicleModel::create(p);
  if (!m.ok()) throw std::runtime_error("vehicle: " + m.error().toString());
  return m.value();
}

json resultJson(const PlanResult& r, bool samples) {
  json j{{"status", std::string(planStatusName(r.status))}, {"message", r.message}, {"stage", r.stage},
         {"time_ms", r.time_ms}, {"length_m", r.length_m}, {"duration_s", r.trajectory.duration()},
         {"cusps", r.cusps}, {"max_abs_curvature", r.max_abs_curvature},
         {"max_curvature_jump", r.max_curvature_jump}, {"min_clearance_m", r.min_clearance_m}};
  if (samples) {
    json arr = json::array();
    for (const TrajectorySample& s : r.trajectory.samples)
      arr.push_back({{"t", s.t}, {"s", s.s}, {"x", s.state.x}, {"y", s.state.y}, {"theta", s.state.theta},
                     {"phi", s.state.phi}, {"v", s.state.v}, {"phi_dot", s.phi_dot}, {"dir", s.direction},
                     {"hx", s.y.x()}, {"hy", s.y.y()}, {"tau", s.tau}, {"kappa", s.kappa}});
    j["samples"] = arr;
  }
  return j;
}

Pose2 poseArg(const Args& a, const std::string& key) {
  const std::vector<double> v = a.numList(key, 3);
  return {v[0], v[1], v[2]};
}

// CPU time of this thread (ms): on a loaded machine the wall time of a plan carries the other
// processes' load; the CPU time does not.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Case {
  std::string name;
  std::shared_ptr<const DistanceField> field;
  Pose2 start, goal;
};

// Moving AI problems give cells only: choose the start/goal heading among 16 directions, first
// the one facing the other end, that gives a collision-free footprint.
std::optional<double> pickHeading(const FootprintChecker& c, const Vec2& p, const Vec2& toward) {
  const double base = std::atan2(toward.y() - p.y(), toward.x() - p.x());
  for (int k = 0; k < 16; ++k) {
    const double th = wrapAngle(base + ((k % 2) ? 1 : -1) * ((k + 1) / 2) * kPi / 8);
    if (c.valid(Pose2{p.x(), p.y(), th})) return th;
  }
  return std::nullopt;
}

int runBench(int argc, char** argv) {
  Args a(argc, argv, {"json"}, {"tpcap", "movingai"});
  a.allowOnly({"tpcap", "movingai", "cell", "limit", "vehicle", "runs", "baseline", "json", "budget-ms", "seed", "export-maps"});
  if (a.has("tpcap") == a.has("movingai")) throw UsageError("give exactly one of --tpcap <files...> or --movingai <map> <scen>");
  const std::string baseline = a.str("baseline", "ompl-rs");
  if (baseline != "ompl-rs" && baseline != "none") throw UsageError("--baseline: ompl-rs or none");
  auto model = loadModel(a);
  const int runs = static_cast<int>(a.integer("runs", 1));
  const double budget = a.num("budget-ms", 2000) / 1e3;
  if (runs < 1 || !(budget > 0)) throw UsageError("--runs and --budget-ms must be > 0");
  std::vector<Case> cases;
  if (a.has("tpcap")) {
    for (const std::string& f : a.multi("tpcap")) {
      auto tc = readTpcapCase(f);
      if (!tc.ok()) throw std::runtime_error(tc.error().toString());
      if (a.has("export-maps")) {  // the case's grid as ROS map_server PGM + YAML, for inspection
        const std::string stem = std::filesystem::path(f).stem().string();
        const Status st = writeRosMap(tc->grid, a.str("export-maps") + "/" + stem + ".yaml");
        if (!st.ok()) throw std::runtime_error(st.error().toString());
      }
      cases.push_back({f, std::make_shared<const DistanceField>(buildDistanceField(tc->grid)), tc->start, tc->goal});
    }
  } else {
    const auto files = a.multi("movingai");
    if (files.size() != 2) throw UsageError("--movingai needs <map> <scen>");
    const double cell = a.num("cell");
    auto grid = readMovingAiMap(files[0], cell);
    if (!grid.ok()) throw std::runtime_error(grid.error().toString());
    auto scen = readMovingAiScen(files[1]);
    if (!scen.ok()) throw std::runtime_error(scen.error().toString());
    auto field = std::make_shared<const DistanceField>(buildDistanceField(*grid));
    FootprintChecker chk(model, field);
    const long limit = a.integer("limit", 50);
    for (const MovingAiProblem& p : *scen) {
      if (static_cast<long>(cases.size()) >= limit) break;
      const Vec2 s = movingAiCellCentre(*grid, p.start_col, p.start_row), g = movingAiCellCentre(*grid, p.goal_col, p.goal_row);
      // The footprint is placed at R: use the heading that fits, skip problems where none does.
      auto ts = pickHeading(chk, s, g), tg = pickHeading(chk, g, s);
      if (!ts || !tg) continue;
      cases.push_back({files[1] + "#" + std::to_string(cases.size()), field, {s.x(), s.y(), *ts}, {g.x(), g.y(), *tg}});
    }
  }
  json per = json::array();
  std::vector<double> t_b, l_b, t_o, l_o, c_b, c_o;
  int solved_b = 0, solved_o = 0;
  double max_jump_b = 0.0, max_jump_o = 0.0;
  for (const Case& c : cases) {
    PlannerOptions o;
    o.budget_s = budget;
    Planner planner(model, c.field, o);
    for (int r = 0; r < runs; ++r) {
      PlanRequest rq;
      rq.start = {c.start.x, c.start.y, c.start.theta, 0.0, 0.0};
      rq.goal = c.goal;
      rq.seed = static_cast<std::uint64_t>(a.integer("seed", 1) + r);
      const double cpu0 = threadCpuMs();
      const PlanResult b = planner.plan(rq);
      const double cpu1 = threadCpuMs();
      PlanResult base;
      base.message = "baseline not run (--baseline none)";
      if (baseline == "ompl-rs") base = planReedsSheppBaseline(model, c.field, o, rq);
      const double cpu2 = threadCpuMs();
      if (b.status == PlanStatus::kExact) { ++solved_b; c_b.push_back(cpu1 - cpu0); t_b.push_back(b.time_ms); l_b.push_back(b.length_m); max_jump_b = std::max(max_jump_b, b.max_curvature_jump); }
      if (base.status == PlanStatus::kExact) { ++solved_o; c_o.push_back(cpu2 - cpu1); t_o.push_back(base.time_ms); l_o.push_back(base.length_m); max_jump_o = std::max(max_jump_o, base.max_curvature_jump); }
      json jb = resultJson(b, false), jo = resultJson(base, false);
      jb["cpu_ms"] = cpu1 - cpu0;
      jo["cpu_ms"] = cpu2 - cpu1;
      per.push_back({{"case", c.name}, {"run", r}, {"bisnav", jb}, {"baseline", jo}});
    }
  }
  const double mt_b = median(t_b), mt_o = median(t_o), ml_b = median(l_b), ml_o = median(l_o);
  const double mc_b = median(c_b), mc_o = median(c_o);
  json out{{"cases", per},
           {"summary",
            {{"cases", static_cast<int>(cases.size()) * runs}, {"solved", solved_b}, {"median_time_ms", mt_b},
             {"median_length_m", ml_b}, {"max_curvature_jump", max_jump_b}, {"median_cpu_ms", mc_b},
             {"baseline", {{"name", "ompl-rs"}, {"solved", solved_o}, {"median_time_ms", mt_o}, {"median_length_m", ml_o}, {"max_curvature_jump", max_jump_o}, {"median_cpu_ms", mc_o}}},
             {"time_ratio", mt_o > 0 ? mt_b / mt_o : 0.0}, {"cpu_ratio", mc_o > 0 ? mc_b / mc_o : 0.0}, {"length_ratio", ml_o > 0 ? ml_b / ml_o : 0.0}}}};
  std::cout << out.dump(a.flag("json") ? -1 : 2) << "\n";
  return 0;
}

int runPlan(int argc, char** argv) {
  Args a(argc, argv, {"json", "no-samples"});
  a.allowOnly({"map", "cell", "vehicle", "start", "goal", "seed", "budget-ms", "margin", "json", "no-samples"});
  auto model = loadModel(a);
  const std::string map_path = a.str("map");
  OccupancyGrid grid;
  if (map_path.size() > 6 && map_path.compare(map_path.size() - 6, 6, ".bnmap") == 0) {
    auto m = loadMapFile(map_path);  // bisnav map (issue 4): the obstacle grid, checksum verified
    if (!m.ok()) throw std::runtime_error(m.error().toString());
    grid = std::move(m.value().obstacles);
  } else {
    auto g = readAnyMap(map_path, a.num("cell", 0.0));
    if (!g.ok()) throw std::runtime_error(g.error().toString());
    grid = std::move(g.value());
  }
  auto field = std::make_shared<const DistanceField>(buildDistanceField(grid));
  PlannerOptions o;
  o.budget_s = a.num("budget-ms", 1000) / 1e3;
  if (!(o.budget_s > 0)) throw UsageError("--budget-ms must be > 0");
  o.safety_margin_m = a.num("margin", 0.0);
  if (!(o.safety_margin_m >= 0 && o.safety_margin_m <= 2.0)) throw UsageError("--margin must be in [0, 2] m");
  Planner planner(model, field, o);
  PlanRequest rq;
  const Pose2 s = poseArg(a, "start");
  rq.start = {s.x, s.y, s.theta, 0.0, 0.0};
  rq.goal = poseArg(a, "goal");
  rq.seed = static_cast<std::uint64_t>(a.integer("seed", 1));
  const PlanResult r = planner.plan(rq);
  std::cout << resultJson(r, !a.flag("no-samples")).dump(a.flag("json") ? -1 : 2) << "\n";
  return r.status == PlanStatus::kExact ? 0 : 1;
}

}  // namespace

int cmdPlan(int argc, char** argv) {
  try {
    if (argc >= 2 && std::string_view(argv[1]) == "bench") return runBench(argc - 1, argv + 1);
    return runPlan(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "bisnav plan: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bisnav plan: %s\n", e.what());
    return 1;
  }
}

}  // namespace bisnav::cli
