#include "server/runtime/scenario_runner.hpp"

#include <chrono>
#include <ctime>
#include <cmath>
#include <map>
#include <mutex>
#include <ostream>
#include <thread>

#include "drivers/sim/simulation.hpp"
#include "navigation/kinematics/vehicle_model.hpp"
#include "server/runtime/manual_driver.hpp"

namespace bisnav {
namespace {

std::mutex& registryMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, ScenarioDriverFactory>& registry() {
  static std::map<std::string, ScenarioDriverFactory> r;
  return r;
}

double r3(double v) { return std::round(v * 1000.0) / 1000.0; }
double r4(double v) { return std::round(v * 10000.0) / 10000.0; }

nlohmann::json tickLine(const sim::Simulation& s, const Command& cmd) {
  const VehicleState& st = s.trueState();
  const OdometrySample& o = s.odometry();
  const Pose2& op = s.odometryPose().odom_from_vehicle;
  nlohmann::json j;
  j["type"] = "tick";
  j["t"] = r4(s.time());
  j["pose"] = {r4(st.x), r4(st.y), r4(st.theta)};
  j["phi"] = r4(st.phi);
  j["v"] = r4(st.v);
  j["cmd"] = {r4(cmd.v), r4(cmd.phi)};
  j["odom"] = {r4(o.v_rear_left), r4(o.v_rear_right), r4(o.phi)};
  j["odom_pose"] = {r4(op.x), r4(op.y), r4(op.theta)};
  nlohmann::json peds = nlohmann::json::array();
  for (const auto& p : s.pedestrians()) peds.push_back({p.id, r3(p.position.x()), r3(p.position.y())});
  j["peds"] = std::move(peds);
  return j;
}

nlohmann::json scanLine(const LaserScan& sc) {
  nlohmann::json j;
  j["type"] = "scan";
  j["t"] = r4(sc.stamp);
  j["scan_time"] = r4(sc.scan_time);
  j["angle_min"] = r4(sc.angle_min);
  j["angle_increment"] = sc.angle_increment;
  std::vector<int> mm(sc.ranges.size()), in(sc.intensities.size());
  for (std::size_t i = 0; i < sc.ranges.size(); ++i) mm[i] = static_cast<int>(std::lround(sc.ranges[i] * 1000.0));
  for (std::size_t i = 0; i < sc.intensities.size(); ++i) in[i] = static_cast<int>(std::lround(sc.intensities[i] * 1000.0));
  j["ranges_mm"] = mm;
  j["intensities_milli"] = in;
  return j;
}

std::uint64_t mix(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull * (stream + 7);
  z = (z ^ (z >> 31)) * 0xBF58476D1CE4E5B9ull;
  return z ^ (z >> 29);
}

}  // namespace

void registerScenarioDriver(const std::string& type, ScenarioDriverFactory factory) {
  std::lock_guard<std::mutex> lock(registryMutex());
  registry()[type] = std::move(factory);
}

// ---- The driver factory: one case per driver type. ----------------------------------------------
// To add a driver: implement ScenarioDriver, then either add an `if (type == "...")` case below
// (and link its library into bisnav_scenario) or call registerScenarioDriver() before the run.
Result<ScenarioDriverPtr> makeScenarioDriver(const std::string& type, const DriverContext& ctx) {
  ScenarioDriverFactory registered;
  {
    std::lock_guard<std::mutex> lock(registryMutex());
    const auto it = registry().find(type);
    if (it != registry().end()) registered = it->second;
  }
  // Called outside the lock: a factory may itself make drivers or run scenarios (autonomous driver).
  if (registered) return registered(ctx);
  if (type == "manual") {
    return toResult([&]() -> ScenarioDriverPtr {
      return std::make_unique<ManualDriver>(parseManualDriverConfig(ctx.config), ctx.model);
    });
  }
  // if (type == "mapping") { ... }      // issue 4: SLAM while the scripted route drives
  // if (type == "autonomous") { ... }   // issue 6: the mission runner
  return makeError(ErrorCode::kInvalidArgument,
                   ctx.config.where() + ": " + ctx.config.keyPath("type") + ": driver type '" + type +
                       "' is not available in this build (built in: manual; registered types are added by their modules)");
}

Result<nlohmann::json> runScenario(const ScenarioConfig& sc, const RunOptions& opt) {
  auto model_r = VehicleModel::create(sc.vehicle);
  if (!model_r) return model_r.error();
  const std::shared_ptr<const VehicleModel> model = *model_r;
  auto world_r = sim::World::create(sc.world);
  if (!world_r) return world_r.error();
  const std::shared_ptr<const sim::World> world = *world_r;

  const std::uint64_t seed = opt.seed_given ? opt.seed : sc.sim.seed;
  sim::SimulationConfig simcfg = sc.sim;
  simcfg.seed = seed;
  sim::Simulation simulation(world, model, simcfg);
  if (auto st = addScenarioPedestrians(sc, *world, seed, &simulation); !st) return st.error();

  if (!sc.driver) return makeError(ErrorCode::kInvalidArgument, sc.file + ": scenario has no driver block");
  const DriverContext ctx{*sc.driver, model, *world, sc.sim.initial, sc.control_period, mix(seed, 1), sc.dir};
  auto driver_r = makeScenarioDriver(sc.driver_type, ctx);
  if (!driver_r) return driver_r.error();
  ScenarioDriverPtr driver = std::move(*driver_r);

  const double dt = sc.control_period;
  const auto max_ticks = static_cast<std::uint64_t>(std::ceil(sc.duration / dt - 1e-9));
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  std::shared_ptr<const LaserScan> pending_scan, pending_rear_scan;
  std::vector<PedestrianTruth> truth_peds;
  std::string end_reason = "time_limit";
  std::uint64_t scans = 0, rear_scans = 0;
  if (opt.log) {
    nlohmann::json head;
    head["type"] = "header";
    head["scenario"] = sc.name;
    head["seed"] = seed;
    head["dt"] = dt;
    head["world"] = sc.world.name;
    head["vehicle"] = sc.vehicle.name;
    *opt.log << head.dump() << '\n';
  }
  while (simulation.ticks() < max_ticks) {
    const double t = simulation.time();
    truth_peds.clear();
    for (const auto& p : simulation.pedestrians())
      truth_peds.push_back({p.id, p.position.x(), p.position.y(), p.velocity.x(), p.velocity.y(), p.radius});
    driver->observeTruth(DriverTruth{t, simulation.trueState(), truth_peds, *world});
    const DriverTickInput in{t, dt, simulation.odometry(), simulation.odometryPose(), pending_scan.get(), pending_rear_scan.get()};
    const Command cmd = driver->tick(in);
    if (opt.log) {
      nlohmann::json line = tickLine(simulation, cmd);
      driver->addTickLog(line);
      *opt.log << line.dump() << '\n';
    }
    if (driver->finished()) {
      end_reason = "driver_finished";
      break;
    }
    simulation.step(cmd, dt);
    pending_scan.reset();
    pending_rear_scan.reset();
    rear_scans += simulation.newRearScans().size();
    if (!simulation.newRearScans().empty()) pending_rear_scan = simulation.newRearScans().back();
    for (const auto& s : simulation.newScans()) {
      ++scans;
      if (opt.log) *opt.log << scanLine(*s).dump() << '\n';
      pending_scan = s;
    }
    bool stop = false;
    for (const auto& e : simulation.collisions().newEvents()) {
      if (opt.log) {
        nlohmann::json ev{{"type", "collision"}, {"t", r4(e.t)}, {"what", e.what}, {"id", e.id},
                          {"at_fault", e.at_fault}, {"car_speed", r4(e.car_speed)},
                          {"while_moving", e.while_moving}, {"car_closing_speed", r4(e.car_closing_speed)},
                          {"pedestrian_present_s", r4(e.pedestrian_present_s)},
                          {"appeared_distance_m", r4(e.appeared_distance_m)},
                          {"appeared_car_speed", r4(e.appeared_car_speed)},
                          {"within_stopping", e.within_stopping},
                          {"observed_before_s", r4(e.observed_before_s)},
                          {"pedestrian_closing_speed", r4(e.pedestrian_closing_speed)},
                          {"contact", {r4(e.contact_point.x()), r4(e.contact_point.y())}},
                          {"normal", {r4(e.normal.x()), r4(e.normal.y())}}};
        *opt.log << ev.dump() << '\n';
      }
      if (sc.stop_on_collision && e.at_fault) stop = true;
    }
    if (stop) {
      end_reason = "collision";
      break;
    }
    if (opt.realtime) std::this_thread::sleep_until(wall0 + std::chrono::duration<double>(simulation.time()));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const auto& col = simulation.collisions();
  nlohmann::json m;
  m["scenario"] = sc.name;
  m["vehicle"] = sc.vehicle.name;
  m["seed"] = seed;
  m["sim_time_s"] = simulation.time();
  m["wall_time_s"] = wall;
  m["realtime_factor"] = wall > 0.0 ? simulation.time() / wall : 0.0;
  // Process CPU time: the realtime factor that does not depend on other load on the machine.
  const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  m["cpu_time_s"] = cpu;
  m["realtime_factor_cpu"] = cpu > 0.0 ? simulation.time() / cpu : 0.0;
  m["ticks"] = simulation.ticks();
  m["scans"] = scans;
  m["rear_scans"] = rear_scans;  // the second laser's (scenario rear_laser), 0 without one
  m["distance_m"] = simulation.distance();
  m["collisions"] = {{"static", col.staticCollisions()},
                     {"static_at_fault", col.staticAtFault()},
                     {"pedestrian", col.pedestrianCollisions()},
                     {"pedestrian_at_fault", col.pedestrianAtFault()},
                     {"pedestrian_while_moving", col.pedestrianWhileMoving()},
                     {"pedestrian_at_fault_fresh", col.pedestrianAtFaultFresh()},
                     {"pedestrian_at_fault_within_stopping", col.pedestrianAtFaultWithinStopping()},
                     {"pedestrian_at_fault_unseen", col.pedestrianAtFaultUnseen()}};
  auto clr = [](double v) { return v < 0.0 ? nlohmann::json(nullptr) : nlohmann::json(v); };
  m["min_clearance_m"] = {{"pedestrian", clr(col.minPedestrianClearance())}, {"static", clr(col.minStaticClearance())}};
  m["pedestrian_spawns_left_out"] = simulation.spawnsLeftOut();
  m["end_reason"] = end_reason;
  m["odometry_drift_m"] = [&] {
    const Pose2 odom_in_map = sc.sim.initial.pose() * simulation.odometryPose().odom_from_vehicle;
    return std::hypot(odom_in_map.x - simulation.trueState().x, odom_in_map.y - simulation.trueState().y);
  }();
  driver->addMetrics(m);
  if (opt.log) {
    nlohmann::json end = m;
    end.erase("wall_time_s");
    end.erase("realtime_factor");
    end.erase("cpu_time_s");
    end.erase("realtime_factor_cpu");
    end["type"] = "end";
    *opt.log << end.dump() << '\n';
  }
  return m;
}

Result<nlohmann::json> runScenarioFile(const std::string& path, const RunOptions& options) {
  auto sc = loadScenarioFile(path);
  if (!sc) return sc.error();
  return runScenario(*sc, options);
}

}  // namespace bisnav
