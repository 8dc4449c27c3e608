// bisnav sim — the headless scenario runner (issue 3).
//   bisnav sim run <scenario.yaml> [--seed N] [--realtime] [--log run.jsonl] [--json] [scenario options]
//   bisnav sim batch <scenario.yaml> --seeds N [--seed0 S] [--json] [scenario options]
// Scenario options (docs/simulator.md): --replay-walk S sets walk_in_s and walk_out_s of every replay
// entry to S, --spawn-clearance M their spawn_clearance_m to M; --rear-laser adds a second laser on the
// middle of the rear bumper facing back (271 beams over 270 deg, 20 m, every 0.1 s, sigma 1 cm) unless
// the scenario has its own rear_laser; --duration S replaces the scenario's simulated time limit;
// --vehicle F runs the scenario with the vehicle file F instead of its own.
// run prints the metrics object (scenario_runner.hpp); batch runs seeds S..S+N-1 (S = 1) and
// summarises every numeric metric generically (mean, min, max, p50, and the seeds of min and max)
// and every boolean metric as a rate (with the seeds where it was false). Nested objects are
// flattened to dotted keys ("collisions.pedestrian_at_fault"). wall-clock metrics are summarised
// too but are the only non-deterministic ones.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/runtime/scenario_runner.hpp"
#include "server/runtime/vehicle_config.hpp"

namespace bisnav::cli {
namespace {

void flatten(const nlohmann::json& j, const std::string& prefix, std::map<std::string, nlohmann::json>* out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) flatten(*it, key, out);
    else (*out)[key] = *it;
  }
}

nlohmann::json summarise(const std::vector<std::pair<std::uint64_t, nlohmann::json>>& runs) {
  std::map<std::string, std::vector<std::pair<double, std::uint64_t>>> nums;
  std::map<std::string, std::vector<std::pair<bool, std::uint64_t>>> bools;
  std::map<std::string, std::map<std::string, int>> strings;
  for (const auto& [seed, m] : runs) {
    std::map<std::string, nlohmann::json> flat;
    flatten(m, "", &flat);
    for (const auto& [k, v] : flat) {
      if (k == "seed") continue;
      if (v.is_boolean()) bools[k].push_back({v.get<bool>(), seed});
      else if (v.is_number()) nums[k].push_back({v.get<double>(), seed});
      else if (v.is_string()) strings[k][v.get<std::string>()]++;
    }
  }
  nlohmann::json out = nlohmann::json::object();
  for (auto& [k, vals] : nums) {
    std::vector<double> xs;
    double sum = 0.0;
    for (const auto& [v, s] : vals) {
      xs.push_back(v);
      sum += v;
    }
    std::sort(xs.begin(), xs.end());
    const auto mn = std::min_element(vals.begin(), vals.end());
    const auto mx = std::max_element(vals.begin(), vals.end());
    const std::size_t n = xs.size();
    const double p50 = n % 2 ? xs[n / 2] : 0.5 * (xs[n / 2 - 1] + xs[n / 2]);
    out[k] = {{"n", n},          {"mean", sum / static_cast<double>(n)}, {"min", xs.front()}, {"max", xs.back()},
              {"p50", p50},      {"min_seed", mn->second},               {"max_seed", mx->second}};
  }
  for (auto& [k, vals] : bools) {
    std::size_t t = 0;
    std::vector<std::uint64_t> false_seeds;
    for (const auto& [v, s] : vals) {
      if (v) ++t;
      else false_seeds.push_back(s);
    }
    out[k] = {{"n", vals.size()}, {"rate", static_cast<double>(t) / static_cast<double>(vals.size())},
              {"false_seeds", false_seeds}};
  }
  for (auto& [k, counts] : strings) out[k] = {{"counts", counts}};
  return out;
}

int usage(const std::string& why) {
  std::fprintf(stderr, "bisnav sim: %s\nusage: bisnav sim run <scenario.yaml> [--seed N] [--realtime] [--log run.jsonl] [--json]\n"
                       "       bisnav sim batch <scenario.yaml> --seeds N [--seed0 S] [--json]\n"
                       "  options (both): [--replay-walk S (0..60 s)] [--spawn-clearance M (0..100 m)] [--rear-laser]\n"
                       "                  [--duration S (0.1..1e6 s, the scenario's time limit)]\n"
                       "                  [--vehicle <vehicle.yaml> (replaces the scenario's vehicle file)]\n", why.c_str());
  return 2;
}

// --replay-walk / --spawn-clearance onto every replay entry of `sc` (range errors name the option),
// --rear-laser, --duration (the scenario's simulated time limit).
void applyScenarioOptions(const Args& args, ScenarioConfig* sc) {
  if (args.flag("rear-laser") && !sc->sim.rear_laser)
    sc->sim.rear_laser = sim::rearBumperLaser(FootprintBox::of(sc->vehicle.footprint).x_min);
  auto number = [&](const char* name, double hi) {
    const double v = args.num(name, 0.0);
    if (!(v >= 0.0 && v <= hi)) throw UsageError(std::string("--") + name + " must be in [0, " + std::to_string(static_cast<int>(hi)) + "]");
    return v;
  };
  for (auto& r : sc->replays) {
    if (args.has("replay-walk")) r.placement.walk_in_s = r.placement.walk_out_s = number("replay-walk", 60.0);
    if (args.has("spawn-clearance")) r.placement.spawn_clearance_m = number("spawn-clearance", 100.0);
  }
  if (args.has("duration")) {
    const double d = args.num("duration", 0.0);
    if (!(d >= 0.1 && d <= 1e6)) throw UsageError("--duration must be in [0.1, 1e6] s");
    sc->duration = d;
  }
  if (sc->replays.empty() && (args.has("replay-walk") || args.has("spawn-clearance")))
    throw UsageError("the scenario has no replayed pedestrians for --replay-walk / --spawn-clearance");
}

// --vehicle: the scenario run with another vehicle file (its limits, body, steering coupling and laser
// mount; a map_from mapping drive keeps its own). A file that does not load is named with the reason; the
// scenario is left as it was.
bool applyVehicleOption(const Args& args, ScenarioConfig* sc) {
  if (!args.has("vehicle")) return true;
  auto v = loadVehicleFile(args.str("vehicle"));
  if (!v) {
    std::fprintf(stderr, "bisnav sim: --vehicle: %s\n", v.error().toString().c_str());
    return false;
  }
  sc->vehicle = std::move(*v);
  sc->vehicle_file = args.str("vehicle");
  return true;
}

}  // namespace

int cmdSim(int argc, char** argv) {
  try {
    const Args args(argc, argv, {"realtime", "json", "rear-laser"});
    const auto& pos = args.positional();
    if (pos.empty()) return usage("missing sub-command (run | batch)");
    if (pos.size() != 2) return usage("expected one scenario file after '" + pos[0] + "'");
    const std::string& file = pos[1];
    if (pos[0] == "run") {
      args.allowOnly({"seed", "realtime", "log", "json", "replay-walk", "spawn-clearance", "rear-laser", "duration", "vehicle"});
      RunOptions opt;
      if (args.has("seed")) {
        const long s = args.integer("seed", 1);
        if (s < 0) throw UsageError("--seed must be >= 0");
        opt.seed = static_cast<std::uint64_t>(s);
        opt.seed_given = true;
      }
      opt.realtime = args.flag("realtime");
      std::ofstream log;
      if (args.has("log")) {
        log.open(args.str("log"), std::ios::binary | std::ios::trunc);
        if (!log) {
          std::fprintf(stderr, "bisnav sim: cannot write log '%s'\n", args.str("log").c_str());
          return 1;
        }
        opt.log = &log;
      }
      auto sc = loadScenarioFile(file);
      if (!sc) {
        std::fprintf(stderr, "bisnav sim: %s\n", sc.error().toString().c_str());
        return 1;
      }
      if (!applyVehicleOption(args, &*sc)) return 1;
      applyScenarioOptions(args, &*sc);
      auto r = runScenario(*sc, opt);
      if (!r) {
        std::fprintf(stderr, "bisnav sim: %s\n", r.error().toString().c_str());
        return 1;
      }
      std::cout << (args.flag("json") ? r->dump() : r->dump(2)) << "\n";
      return 0;
    }
    if (pos[0] == "batch") {
      args.allowOnly({"seeds", "seed0", "json", "replay-walk", "spawn-clearance", "rear-laser", "duration", "vehicle"});
      const long n = args.integer("seeds", 0);
      if (n < 1 || n > 100000) throw UsageError("--seeds N must be in [1, 100000]");
      const long s0 = args.integer("seed0", 1);
      if (s0 < 0) throw UsageError("--seed0 must be >= 0");
      auto sc = loadScenarioFile(file);
      if (!sc) {
        std::fprintf(stderr, "bisnav sim: %s\n", sc.error().toString().c_str());
        return 1;
      }
      if (!applyVehicleOption(args, &*sc)) return 1;
      applyScenarioOptions(args, &*sc);
      std::vector<std::pair<std::uint64_t, nlohmann::json>> runs;
      for (long k = 0; k < n; ++k) {
        RunOptions opt;
        opt.seed = static_cast<std::uint64_t>(s0 + k);
        opt.seed_given = true;
        auto r = runScenario(*sc, opt);
        if (!r) {
          std::fprintf(stderr, "bisnav sim: seed %ld: %s\n", s0 + k, r.error().toString().c_str());
          return 1;
        }
        runs.emplace_back(opt.seed, std::move(*r));
      }
      nlohmann::json out{{"scenario", sc->name}, {"seeds", n}, {"seed0", s0}, {"metrics", summarise(runs)}};
      std::cout << (args.flag("json") ? out.dump() : out.dump(2)) << "\n";
      return 0;
    }
    return usage("unknown sub-command '" + pos[0] + "' (run | batch)");
  } catch (const UsageError& e) {
    return usage(e.what());
  }
}

}  // namespace bisnav::cli
