// The "autonomous" scenario driver (see autonomous_driver.hpp).
#include "server/runtime/autonomous_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "navigation/core/angle.hpp"
#include "navigation/core/clock.hpp"
#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/mapping/distance_field.hpp"
#include "navigation/planning/planner.hpp"
#include "server/runtime/exec_metrics.hpp"
#include "server/runtime/map_store.hpp"
#include "server/runtime/mission_runner.hpp"
#include "server/runtime/replan_planner.hpp"
#include "server/runtime/scenario_runner.hpp"
#include "server/runtime/slam_localiser.hpp"
#include "server/runtime/yaml_view.hpp"

namespace bisnav {
namespace {

struct AutoConfig {
  std::string map_file, map_from;
  std::optional<YamlView> mapping;
  Pose2 goal;
  double pos_tol = 0.3, head_tol = rad(10.0);
  double speed = 1.5;
  bool slam = true;
  SlamFilterType filter = SlamFilterType::kGpf;
  bool prediction = true, avoidance = true, static_relief = true;
  bool crowd_creep = true;  // navigation/avoidance/crowd_creep.hpp (on by default since session 15: docs/execution.md)
  double crowd_reverse_speed = BlindZoneOptions{}.crowd_reverse_speed;  // m/s, blind_zone_guard.hpp (0 = no cap)
  CrowdDetourOptions crowd_detour;  // crowd_detour.hpp (scenario key crowd_detour: true | false | {options})
  StaticReliefOptions relief;  // static_relief_options (navigation/avoidance/static_relief.hpp)
  double budget_s = 5.0, safety_margin = 0.15, replan_latency_s = 0.5;
  int attempts = 3;
  double steer_lag_s = 0.0;  // identified steering-servo time constant (flat law lead)
  double speed_lag_s = 0.0;  // identified speed-servo time constant (flat law speed lead, FlatLawOptions::speed_lead_s)
  double kappa_margin = 0.98;  // the planner default; lower = steering authority left for the feedback
  double max_reverse_m = 10.0;  // a replan reversing farther is tried again forward-only (front laser only)
  long forward_search_iterations = 0;  // forward_first's stored-map forward search, 0 = the planner's (replan_planner.hpp)
  double people_margin_m = 1.0;  // replans keep unexplained (live) obstacles this far (replan_planner.hpp)
  double flat_pos = 1.0, flat_head = rad(15.0);
};

std::string readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// crowd_detour: true | false | {enabled, min_pedestrians, corridor_half_width_m, skip_m, look_ahead_m,
// max_age_s, persist_s, cooldown_s, disc_radius_m, max_extra_m, memory_s, max_reverse_m} (crowd_detour.hpp).
CrowdDetourOptions crowdDetourFrom(const YamlView& driver, CrowdDetourOptions o) {
  if (driver.node()["crowd_detour"].IsScalar()) {
    o.enabled = driver.boolean("crowd_detour", o.enabled);
    return o;
  }
  const YamlView c = driver.child("crowd_detour");
  c.rejectUnknown({"enabled", "min_pedestrians", "corridor_half_width_m", "skip_m", "look_ahead_m", "max_age_s",
                   "persist_s", "cooldown_s", "disc_radius_m", "max_extra_m", "memory_s", "max_reverse_m"});
  o.enabled = c.boolean("enabled", o.enabled);
  o.min_pedestrians = c.integer("min_pedestrians", o.min_pedestrians, 1, CrowdSnapshot::kCapacity);
  o.corridor_half_width_m = c.number("corridor_half_width_m", o.corridor_half_width_m, 0.1, 20.0);
  o.skip_m = c.number("skip_m", o.skip_m, 0.0, 100.0);
  o.look_ahead_m = c.number("look_ahead_m", o.look_ahead_m, 1.0, 200.0);
  if (o.look_ahead_m <= o.skip_m) c.fail("look_ahead_m", "must be greater than skip_m");
  o.max_age_s = c.number("max_age_s", o.max_age_s, 0.0, 60.0);
  o.persist_s = c.number("persist_s", o.persist_s, 0.0, 60.0);
  o.cooldown_s = c.number("cooldown_s", o.cooldown_s, 0.0, 600.0);
  o.disc_radius_m = c.number("disc_radius_m", o.disc_radius_m, 0.1, 10.0);
  o.max_extra_m = c.number("max_extra_m", o.max_extra_m, 0.0, 10000.0);
  o.memory_s = c.number("memory_s", o.memory_s, 0.0, 3600.0);
  o.max_reverse_m = c.number("max_reverse_m", o.max_reverse_m, 0.0, 1000.0);
  return o;
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Each rebuilt executable maps anew under a new key; the caches of the same scenario that nobody
// used for a day (other builds may still use theirs) are removed, so the temp directory does not
// collect one map per build.
void removeStaleMapCaches(const std::string& keep, const std::string& prefix) {
  std::error_code ec;
  const auto dir = std::filesystem::path(keep).parent_path();
  const auto now = std::filesystem::file_time_type::clock::now();
  for (auto it = std::filesystem::directory_iterator(dir, ec); !ec && it != std::filesystem::directory_iterator();
       it.increment(ec)) {
    const auto& p = it->path();
    const std::string name = p.filename().string();
    if (p == keep || name.rfind(prefix, 0) != 0 || p.extension() != ".bnmap") continue;
    std::error_code e2;
    const auto mtime = std::filesystem::last_write_time(p, e2);
    if (!e2 && now - mtime > std::chrono::hours(24)) std::filesystem::remove(p, e2);
  }
}

// The map of a mapping scenario, built once and cached in the temp directory.
Result<StoredMap> mapFromScenario(const std::string& file, nlohmann::json* info) {
  auto sc = loadScenarioFile(file);
  if (!sc) return sc.error();
  if (sc->driver_type != "mapping")
    return makeError(ErrorCode::kInvalidArgument, file + ": map_from needs a scenario whose driver type is mapping");
  // The key hashes the scenario, world and vehicle files AND the running executable's identity
  // (size + modification time of /proc/self/exe): a rebuilt binary (new SLAM / mapping code)
  // re-maps instead of reusing a map made by older code.
  std::string exe_id = "no-exe";
  {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const auto size = std::filesystem::file_size(exe, ec);
      const auto mtime = std::filesystem::last_write_time(exe, ec);
      if (!ec)
        exe_id = exe.string() + ":" + std::to_string(size) + ":" +
                 std::to_string(mtime.time_since_epoch().count());
    }
  }
  const std::uint64_t h =
      fnv1a(exe_id, fnv1a(readAll(sc->vehicle_file), fnv1a(readAll(sc->world_file), fnv1a(readAll(file)))));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  const std::string cache =
      (std::filesystem::temp_directory_path() / ("bisnav-map-" + sc->name + "-" + hex + ".bnmap")).string();
  (*info)["cache"] = cache;
  if (std::filesystem::exists(cache)) {
    auto m = loadMapFile(cache);
    if (m) {
      std::error_code touch;  // in use: not stale (removeStaleMapCaches)
      std::filesystem::last_write_time(cache, std::filesystem::file_time_type::clock::now(), touch);
      (*info)["built"] = false;
      return m;
    }
  }
  YAML::Node node = YAML::Clone(sc->driver->node());
  const std::string tmp = cache + ".part" + std::to_string(::getpid());
  node["save_map"] = tmp;
  sc->driver = YamlView(node, std::make_shared<const std::string>(sc->driver->file()), sc->driver->path());
  auto run = runScenario(*sc, RunOptions{});
  if (!run) return run.error();
  if (!(*run).contains("map_saved") || !(*run)["map_saved"].is_string() || (*run)["map_saved"] != tmp)
    return makeError(ErrorCode::kInternal, file + ": the mapping run did not save its map",
                     (*run).value("map_saved", nlohmann::json()).dump());
  std::error_code ec;
  std::filesystem::rename(tmp, cache, ec);
  if (!ec) removeStaleMapCaches(cache, "bisnav-map-" + sc->name + "-");
  (*info)["built"] = true;
  (*info)["mapping_localisation"] = (*run)["localisation"];
  return loadMapFile(ec ? tmp : cache);
}

class AutonomousDriver final : public ScenarioDriver {
 public:
  AutonomousDriver(AutoConfig cfg, const DriverContext& ctx, ScenarioDriverPtr mapping, std::optional<StoredMap> map,
                   nlohmann::json map_info)
      : cfg_(std::move(cfg)),
        model_(ctx.model),
        seed_(ctx.seed),
        dt_(ctx.control_period_s),
        mapping_(std::move(mapping)),
        map_info_(std::move(map_info)),
        metrics_(ctx.model->params().limits) {
    start_in_map_ = ctx.initial_state.pose();
    if (map) setMap(std::move(*map));
    phase_ = mapping_ ? Phase::kMapping : Phase::kPlanning;
  }

  void observeTruth(const DriverTruth& truth) override {
    truth_ = truth.state;
    if (mapping_ && phase_ == Phase::kMapping) mapping_->observeTruth(truth);
  }

  Command tick(const DriverTickInput& in) override {
    if (phase_ == Phase::kMapping) return tickMapping(in);
    if (phase_ == Phase::kPlanning) return tickPlanning(in);
    if (phase_ == Phase::kExecuting) return tickExecuting(in);
    return Command::stop(in.odometry.phi);
  }

  bool finished() const override { return phase_ == Phase::kDone; }

  void addTickLog(nlohmann::json& line) const override {
    line["phase"] = phaseName();
    if (runner_) {
      const TickTelemetry& t = runner_->lastTelemetry();
      line["mode"] = std::string(controlModeName(t.mode));
      line["est"] = {std::round(t.pose.x * 1e4) / 1e4, std::round(t.pose.y * 1e4) / 1e4,
                     std::round(t.pose.theta * 1e5) / 1e5};
      line["tau"] = std::round(t.tau * 1e3) / 1e3;
      auto r4 = [](double x) { return std::round(x * 1e4) / 1e4; };
      // Execution diagnostics: H*(tau), H of the estimate, errors (dx, dy, dtheta), the commands of
      // the law / after the avoidance / after the limiter, the limiter flags and the nearest sector.
      line["nominal"] = {r4(t.nominal.x()), r4(t.nominal.y())};
      line["flat"] = {r4(t.flat_point.x()), r4(t.flat_point.y())};
      line["err"] = {r4(t.errors.dx), r4(t.errors.dy), r4(t.errors.dtheta)};
      line["desired"] = {r4(t.desired.v), r4(t.desired.phi)};
      line["avoided"] = {r4(t.avoided.v), r4(t.avoided.phi)};
      line["applied"] = {r4(t.applied.v), r4(t.applied.phi)};
      line["limiter"] = t.limiter_flags;
      double dmin = 1e9;
      for (int i = 0; i < t.sector_count; ++i) dmin = std::min(dmin, t.sectors[static_cast<std::size_t>(i)]);
      line["sector_min"] = r4(dmin);
      line["mapped"] = {t.mapped_returns, t.scan_returns};
      nlohmann::json se = nlohmann::json::array(), sr = nlohmann::json::array();
      for (int i = 0; i < t.sector_count; ++i) {
        se.push_back(std::round(t.sectors[static_cast<std::size_t>(i)] * 100) / 100);
        sr.push_back(std::round(t.sectors_raw[static_cast<std::size_t>(i)] * 100) / 100);
      }
      line["sectors"] = se;
      line["sectors_raw"] = sr;
      line["tracks"] = t.moving_tracks;
      line["rear_clear"] = t.rear_clear_m >= 1e8 ? nlohmann::json(nullptr) : nlohmann::json(r4(t.rear_clear_m));
      line["remembered"] = t.remembered_tracks;
      line["fused_v"] = r4(t.fused_v);
      line["gov"] = t.governor_cap >= 1e8 ? nlohmann::json(nullptr) : nlohmann::json(r4(t.governor_cap));
      if (t.stop_band) line["band"] = true;
      if (t.governor_who[4] >= 0.0)
        line["gov_who"] = {r4(t.governor_who[0]), r4(t.governor_who[1]), r4(t.governor_who[2]), r4(t.governor_who[3]), r4(t.governor_who[4])};
      line["blocked"] = std::round(t.blocked_for_s * 100) / 100;
      line["tau_rate"] = std::round(t.tau_rate * 1e3) / 1e3;
      line["creep"] = t.creep;
      if (t.creep_free_m >= 0.0) line["creep_free"] = r4(t.creep_free_m);
      line["out_of_view"] = t.out_of_view_near;
      line["crowd"] = t.crowd_ahead;
      line["tick_us"] = std::round(t.tick_us);
      if (t.trajectory_id != 0 && t.trajectory_id != logged_trajectory_) {
        // The whole plan once per trajectory (t, y, dy, ddy, dddy, v, phi, kappa, dir), for analysis.
        logged_trajectory_ = t.trajectory_id;
        for (const auto& tr : trajectories_) {
          if (tr->id != t.trajectory_id) continue;
          nlohmann::json rows = nlohmann::json::array();
          for (const auto& s : tr->samples)
            rows.push_back({s.t, s.y.x(), s.y.y(), s.dy.x(), s.dy.y(), s.ddy.x(), s.ddy.y(), s.dddy.x(), s.dddy.y(),
                            s.state.v, s.state.phi, s.kappa, s.direction, s.state.x, s.state.y, s.state.theta});
          line["trajectory"] = {{"id", tr->id}, {"samples", rows}};
        }
      }
      if (t.replan != ReplanReason::kNone) line["replan"] = std::string(replanReasonName(t.replan));
    }
  }

  void addMetrics(nlohmann::json& m) const override {
    m["map"] = map_info_;
    m["localiser"] = cfg_.slam ? (slam_ ? slam_->name() : "slam") : "odometry";
    m["prediction"] = cfg_.prediction;
    m["static_relief"] = cfg_.static_relief;
    m["crowd_creep"] = runner_ ? runner_->creepActive() : cfg_.crowd_creep;  // as the runner applies it (needs the prediction)
    m["crowd_detour"] = cfg_.crowd_detour.enabled;
    m["plan"] = plan_info_;
    m["replans_failed"] = replans_failed_;
    m["replan_log"] = replan_log_;
    m["end_phase"] = phaseName();
    metrics_.write(m, runner_ ? runner_->replans() : 0, runner_ && runner_->arrived());
    if (runner_) {
      const Pose2 p = truth_.pose();
      m["goal_error"] = {{"position_m", std::hypot(p.x - cfg_.goal.x, p.y - cfg_.goal.y)},
                         {"heading_deg", deg(std::fabs(angleDiff(p.theta, cfg_.goal.theta)))}};
    }
  }

 private:
  enum class Phase { kMapping, kPlanning, kExecuting, kDone };
  const char* phaseName() const {
    switch (phase_) {
      case Phase::kMapping: return "mapping";
      case Phase::kPlanning: return "planning";
      case Phase::kExecuting: return "executing";
      case Phase::kDone: return "done";
    }
    return "?";
  }

  void setMap(StoredMap map) {
    map_ = std::move(map);
    field_ = std::make_shared<const DistanceField>(buildDistanceField(map_.obstacles));
  }

  Command tickMapping(const DriverTickInput& in) {
    const Command c = mapping_->tick(in);
    if (!mapping_->finished()) return c;
    // End of the route: save the map (the mapping driver writes it in addMetrics), reload it, and
    // start from the mapping SLAM's estimate.
    nlohmann::json mm, line;
    mapping_->addTickLog(line);
    mapping_->addMetrics(mm);
    map_info_["mapping_localisation"] = mm["localisation"];
    map_info_["mapping_landmarks"] = mm["landmarks"];
    if (line.contains("slam") && line["slam"].size() == 3)
      start_in_map_ = Pose2{line["slam"][0].get<double>(), line["slam"][1].get<double>(), line["slam"][2].get<double>()};
    const std::string saved = mm.value("map_saved", nlohmann::json()).is_string() ? mm["map_saved"].get<std::string>() : "";
    auto loaded = saved.empty() ? Result<StoredMap>(makeError(ErrorCode::kInternal, "mapping phase saved no map"))
                                : loadMapFile(saved);
    if (!saved.empty()) std::filesystem::remove(saved);
    if (!loaded) {
      map_info_["error"] = loaded.error().toString();
      phase_ = Phase::kDone;
    } else {
      setMap(std::move(*loaded));
      phase_ = Phase::kPlanning;
    }
    mapping_end_odom_ = in.odometry_pose.odom_from_vehicle;
    return Command::stop(in.odometry.phi);
  }

  PlannerOptions plannerOptions() const {
    PlannerOptions po;
    const auto& lim = model_->params().limits;
    po.budget_s = cfg_.budget_s;
    po.dt = dt_;
    po.safety_margin_m = cfg_.safety_margin;
    po.v_max = cfg_.speed;
    po.v_reverse_max = std::min(lim.v_reverse_max, 0.5 * cfg_.speed);
    po.a_max = 0.5 * lim.a_max;
    po.j_max = 0.5 * lim.j_max;
    po.a_lat_max = 0.5 * lim.a_lat_max;
    po.phi_rate_max = 0.8 * lim.phi_rate_max;
    // Steering authority for the feedback (planner.kappa_margin): at the default 0.98 of kappa_max the
    // flat law saturates phi_max around the cusp of exec_static; 0.85 was tried and gave a different,
    // more winding car-park route (worse tracking), so the default stays.
    po.kappa_margin = cfg_.kappa_margin;
    return po;
  }

  Command tickPlanning(const DriverTickInput& in) {
    // Wait until the car stands still (after a mapping phase), then plan from the start.
    const double v = in.odometry.vRear();
    if (std::fabs(v) > 0.02) return Command::stop(in.odometry.phi);
    const Pose2 start = start_in_map_ * (mapping_ ? mapping_end_odom_.inverse() * in.odometry_pose.odom_from_vehicle
                                                  : in.odometry_pose.odom_from_vehicle);
    VehicleState s;
    s.x = start.x, s.y = start.y, s.theta = start.theta, s.phi = in.odometry.phi;
    const Planner planner(model_, field_, plannerOptions());
    PlanResult r;
    for (int a = 0; a < cfg_.attempts; ++a) {
      PlanRequest req;
      req.start = s;
      req.goal = cfg_.goal;
      req.seed = seed_ + 1000u * static_cast<std::uint64_t>(a);
      r = planner.plan(req);
      plan_info_ = {{"status", std::string(planStatusName(r.status))}, {"message", r.message}, {"attempts", a + 1},
                    {"time_ms", r.time_ms}, {"length_m", r.length_m}, {"cusps", r.cusps},
                    {"duration_s", r.trajectory.duration()}, {"stage", r.stage}, {"min_clearance_m", r.min_clearance_m}};
      if (r.status == PlanStatus::kExact) break;
    }
    if (r.status != PlanStatus::kExact) {
      phase_ = Phase::kDone;
      return Command::stop(in.odometry.phi);
    }
    startRunner(in, start, std::make_shared<Trajectory>(std::move(r.trajectory)));
    phase_ = Phase::kExecuting;
    return tickExecuting(in);
  }

  void startRunner(const DriverTickInput& in, const Pose2& start, std::shared_ptr<const Trajectory> traj) {
    MissionRunnerOptions opt;
    opt.goal = cfg_.goal;
    opt.goal_position_tol_m = cfg_.pos_tol;
    opt.goal_heading_tol_rad = cfg_.head_tol;
    opt.use_avoidance = cfg_.avoidance;
    opt.limits = limitTableFrom(model_->params().limits);
    opt.selector.flat_dist_out = cfg_.flat_pos;
    opt.selector.flat_dist_in = 0.5 * cfg_.flat_pos;
    opt.selector.flat_heading_out = cfg_.flat_head;
    opt.selector.flat_heading_in = 0.5 * cfg_.flat_head;
    opt.odometry_max_age_s = 4.0 * dt_;
    opt.flat_law.steer_lead_s = cfg_.steer_lag_s;
    opt.flat_law.speed_lead_s = cfg_.speed_lag_s;
    opt.speed_servo.tau_s = cfg_.speed_lag_s;  // the limiter's servo guard (command_limiter.hpp)
    opt.static_relief = cfg_.relief;
    opt.creep.enabled = cfg_.crowd_creep;
    opt.blind_zone.crowd_reverse_speed = cfg_.crowd_reverse_speed;
    opt.crowd_detour = cfg_.crowd_detour;
    const Pose2 map_from_odom = start * in.odometry_pose.odom_from_vehicle.inverse();
    std::unique_ptr<Localiser> loc;
    if (cfg_.slam) {
      SlamLocaliserOptions so;
      so.filter = cfg_.filter;
      auto sl = std::make_unique<SlamLocaliser>(model_, map_.landmarks, start, so);
      slam_ = sl.get();
      loc = std::move(sl);
    } else {
      loc = std::make_unique<OdometryLocaliser>(map_from_odom);
    }
    clock_.set(in.t);
    runner_ = std::make_unique<MissionRunner>(model_, std::move(loc), opt, clock_,
                                              [this](const ReplanRequest& r) { pending_ = r; });
    runner_->setPrediction(cfg_.prediction);
    if (cfg_.static_relief) runner_->setStaticMap(field_);  // the mapping run's map, never the replan overlays
    trajectories_.push_back(traj);
    runner_->offerTrajectory(std::move(traj));
    exec_t0_ = in.t;
    metrics_.reserve(static_cast<std::size_t>(4000.0 / dt_));
  }

  // The replan: the shared policy of bisnavd (replan_planner.hpp) on the map plus the recent scans.
  void replan(const ReplanRequest& req) {
    PlanRequest pr;
    pr.start = req.from;
    pr.goal = req.goal;
    pr.seed = seed_ + 7919u * req.sequence;
    const ReplanPolicy policy =
        replanPolicyFor(runner_.get(), req, cfg_.people_margin_m, cfg_.max_reverse_m, cfg_.forward_search_iterations);
    const int remembered = runner_ ? runner_->latestTelemetry().remembered_tracks : 0;
    const ReplanOutcome out = planReplan(model_, map_.obstacles, *field_, recent_scans_.snapshot(), pr, plannerOptions(),
                                         policy, remembered);
    const PlanResult& r = out.result;
    nlohmann::json attempts = nlohmann::json::array();
    for (const ReplanAttempt& a : out.attempts)
      attempts.push_back({{"people_margin_m", a.people_margin_m}, {"safety_margin_m", a.safety_margin_m},
                          {"forward_only", a.forward_only}, {"stored_only", a.stored_only},
                          {"reverse_cost_factor", a.reverse_cost_factor},
                          {"status", std::string(planStatusName(a.status))}, {"message", a.message}});
    nlohmann::json info = {{"t", req.t}, {"reason", std::string(replanReasonName(req.reason))},
                           {"reverse_m", out.reverse_m}, {"forward_only", out.forward_only},
                           {"forward_first", policy.forward_first}, {"stored_only", out.stored_only},
                           {"short_reverse", out.short_reverse},
                           {"freed_start", out.freed_start},
                           {"crowd", policy.crowd.size()}, {"crowd_detour", out.crowd_detour},
                           {"people_margin_m", out.people_margin_m}, {"attempts", std::move(attempts)},
                           {"status", std::string(planStatusName(r.status))}, {"length_m", r.length_m},
                           {"message", r.message}, {"from", {req.from.x, req.from.y, req.from.theta}}};
    replan_log_.push_back(info);
    if (r.status == PlanStatus::kExact) {
      ready_ = std::make_shared<Trajectory>(r.trajectory);
      ready_t_ = req.t + cfg_.replan_latency_s;
    } else {
      ++replans_failed_;
      runner_->replanFailed();
    }
  }

  Command tickExecuting(const DriverTickInput& in) {
    if (slam_) slam_->correct(in.t, in.odometry, in.odometry_pose, in.scan);
    if (ready_ && in.t >= ready_t_ - 1e-9) {
      trajectories_.push_back(ready_);
      runner_->offerTrajectory(std::move(ready_));
      ready_.reset();
    }
    clock_.set(in.t);
    if (in.rear_scan) runner_->observeAuxScan(*in.rear_scan);
    const Command cmd = runner_->tick(in.dt, in.odometry, in.odometry_pose, in.scan);
    const TickTelemetry& tel = runner_->lastTelemetry();
    if (in.scan) recent_scans_.add(std::make_shared<const LaserScan>(*in.scan), tel.pose);  // for replans
    const Trajectory* traj = nullptr;
    for (const auto& tr : trajectories_)
      if (tr->id == tel.trajectory_id) traj = tr.get();
    if (!traj && !trajectories_.empty()) traj = trajectories_.back().get();
    metrics_.add(in.t - exec_t0_, in.dt, truth_, tel, traj, slam_ ? slam_->lastCorrectionUs() : 0.0);
    if (pending_) {
      const ReplanRequest r = *pending_;
      pending_.reset();
      replan(r);
    }
    if (runner_->arrived()) {
      if (std::fabs(truth_.v) < 0.02 || ++arrived_ticks_ > static_cast<int>(3.0 / dt_)) phase_ = Phase::kDone;
    }
    return cmd;
  }

  AutoConfig cfg_;
  std::shared_ptr<const VehicleModel> model_;
  std::uint64_t seed_;
  double dt_;
  ScenarioDriverPtr mapping_;
  nlohmann::json map_info_, plan_info_ = nlohmann::json::object();
  nlohmann::json replan_log_ = nlohmann::json::array();
  StoredMap map_;
  std::shared_ptr<const DistanceField> field_;
  RecentScans recent_scans_;  // the newest scans with the pose of R at each (replans)
  Pose2 start_in_map_, mapping_end_odom_;
  Phase phase_ = Phase::kPlanning;
  VehicleState truth_;
  ManualClock clock_;
  std::unique_ptr<MissionRunner> runner_;
  SlamLocaliser* slam_ = nullptr;
  std::vector<std::shared_ptr<const Trajectory>> trajectories_;
  std::optional<ReplanRequest> pending_;
  std::shared_ptr<const Trajectory> ready_;
  double ready_t_ = 0.0, exec_t0_ = 0.0;
  int arrived_ticks_ = 0;
  mutable std::uint64_t logged_trajectory_ = 0;  // addTickLog: the last trajectory written to the log
  std::size_t replans_failed_ = 0;
  ExecMetrics metrics_;
};

Result<ScenarioDriverPtr> makeAutonomousDriver(const DriverContext& ctx) {
  AutoConfig cfg;
  std::optional<StoredMap> map;
  nlohmann::json info = nlohmann::json::object();
  ScenarioDriverPtr mapping;
  auto parsed = toResult([&]() -> bool {
    const YamlView& b = ctx.config;
    b.rejectUnknown({"type", "map", "map_from", "mapping", "goal", "goal_tolerance", "speed", "localiser", "filter",
                     "prediction", "avoidance", "static_relief", "static_relief_options", "crowd_creep", "crowd_reverse_speed", "crowd_detour", "planner",
                     "selector", "actuator_lag"});
    const int sources = (b.has("map") ? 1 : 0) + (b.has("map_from") ? 1 : 0) + (b.has("mapping") ? 1 : 0);
    if (sources != 1) b.fail("map", "give exactly one map source: map (saved file), map_from (mapping scenario) or mapping (phase)");
    if (b.has("map")) cfg.map_file = resolvePath(ctx.scenario_dir, b.string("map"));
    if (b.has("map_from")) cfg.map_from = resolvePath(ctx.scenario_dir, b.string("map_from"));
    if (b.has("mapping")) cfg.mapping = b.child("mapping");
    const YamlView g = b.child("goal");
    g.rejectUnknown({"x", "y", "theta_deg"});
    cfg.goal = Pose2{g.number("x", -1e5, 1e5), g.number("y", -1e5, 1e5), rad(g.number("theta_deg", 0.0, -360.0, 360.0))};
    if (auto t = b.optional("goal_tolerance")) {
      t->rejectUnknown({"position", "heading_deg"});
      cfg.pos_tol = t->number("position", 0.3, 0.01, 10.0);
      cfg.head_tol = rad(t->number("heading_deg", 10.0, 0.1, 180.0));
    }
    cfg.speed = b.number("speed", 1.5, 0.1, ctx.model->params().limits.v_max);
    cfg.slam = b.oneOf("localiser", "slam", {"slam", "odometry"}) == "slam";
    cfg.filter = b.oneOf("filter", "gpf", {"gpf", "ekf"}) == "ekf" ? SlamFilterType::kEkf : SlamFilterType::kGpf;
    cfg.prediction = b.boolean("prediction", true);
    cfg.avoidance = b.boolean("avoidance", true);
    cfg.static_relief = b.boolean("static_relief", true);
    cfg.crowd_creep = b.boolean("crowd_creep", cfg.crowd_creep);
    cfg.crowd_reverse_speed = b.number("crowd_reverse_speed", cfg.crowd_reverse_speed, 0.0, 5.0);
    if (b.has("crowd_detour")) cfg.crowd_detour = crowdDetourFrom(b, cfg.crowd_detour);
    if (auto r = b.optional("static_relief_options")) {
      r->rejectUnknown({"relief_m", "guard_m", "ramp_m", "match_radius_m"});
      cfg.relief.relief_m = r->number("relief_m", cfg.relief.relief_m, 0.0, 50.0);
      cfg.relief.guard_m = r->number("guard_m", cfg.relief.guard_m, 0.0, 10.0);
      cfg.relief.ramp_m = r->number("ramp_m", cfg.relief.ramp_m, 0.01, 10.0);
      cfg.relief.match_radius_m = r->number("match_radius_m", cfg.relief.match_radius_m, 0.01, 2.0);
    }
    if (auto p = b.optional("planner")) {
      p->rejectUnknown({"budget_s", "safety_margin", "attempts", "replan_latency_s", "kappa_margin", "max_reverse_m",
                        "people_margin_m", "forward_search_iterations"});
      cfg.max_reverse_m = p->number("max_reverse_m", 10.0, 0.0, 1000.0);
      cfg.people_margin_m = p->number("people_margin_m", 1.0, 0.0, 3.0);
      cfg.forward_search_iterations = p->integer("forward_search_iterations", 0, 0, 5000000);
      cfg.kappa_margin = p->number("kappa_margin", 0.98, 0.3, 0.98);
      cfg.budget_s = p->number("budget_s", 5.0, 0.05, 120.0);
      cfg.safety_margin = p->number("safety_margin", 0.15, 0.0, 2.0);
      cfg.attempts = p->integer("attempts", 3, 1, 20);
      cfg.replan_latency_s = p->number("replan_latency_s", 0.5, 0.0, 30.0);
    }
    if (auto l = b.optional("actuator_lag")) {
      l->rejectUnknown({"steer_s", "speed_s"});
      cfg.steer_lag_s = l->number("steer_s", 0.0, 0.0, 2.0);
      cfg.speed_lag_s = l->number("speed_s", 0.0, 0.0, 2.0);
    }
    if (auto s = b.optional("selector")) {
      s->rejectUnknown({"flat_position_m", "flat_heading_deg"});
      cfg.flat_pos = s->number("flat_position_m", 1.0, 0.05, 10.0);
      cfg.flat_head = rad(s->number("flat_heading_deg", 15.0, 1.0, 90.0));
    }
    if (cfg.mapping) {
      YAML::Node node = YAML::Clone(cfg.mapping->node());
      node["type"] = "mapping";
      node["save_map"] = (std::filesystem::temp_directory_path() /
                          ("bisnav-phase-" + std::to_string(::getpid()) + "-" + std::to_string(ctx.seed) + ".bnmap"))
                             .string();
      const YamlView mb(node, std::make_shared<const std::string>(cfg.mapping->file()), cfg.mapping->path());
      const DriverContext mctx{mb, ctx.model, ctx.world, ctx.initial_state, ctx.control_period_s, ctx.seed, ctx.scenario_dir};
      auto d = makeScenarioDriver("mapping", mctx);
      if (!d) b.fail("mapping", d.error().message);
      mapping = std::move(*d);
    }
    return true;
  });
  if (!parsed) return parsed.error();
  if (!cfg.map_file.empty()) {
    auto m = loadMapFile(cfg.map_file);
    if (!m) return makeError(ErrorCode::kInvalidArgument, ctx.config.where() + ": driver.map: " + m.error().toString());
    info["file"] = cfg.map_file;
    map = std::move(*m);
  } else if (!cfg.map_from.empty()) {
    auto m = mapFromScenario(cfg.map_from, &info);
    if (!m) return makeError(m.error().code, ctx.config.where() + ": driver.map_from: " + m.error().toString());
    info["from"] = cfg.map_from;
    map = std::move(*m);
  } else {
    info["phase"] = true;
  }
  return ScenarioDriverPtr(std::make_unique<AutonomousDriver>(std::move(cfg), ctx, std::move(mapping), std::move(map), std::move(info)));
}

}  // namespace

void registerAutonomousDriver() { registerScenarioDriver("autonomous", makeAutonomousDriver); }

}  // namespace bisnav
