// The http::ApiBackend of bisnavd: what the REST and WebSocket layers call (io thread, auth
// worker). Reads are snapshots; workflow transitions happen under wf_mu_; nothing here waits for
// the control tick or the planner.
#include "server/runtime/app_impl.hpp"

namespace bisnav::detail {

double AppImpl::uptime() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

std::shared_ptr<const http::TelemetryFrame> AppImpl::telemetry() const {
  std::lock_guard lk(frame_mu_);  // a shared_ptr copy under a priority-inheriting mutex
  return frame_;
}

http::MissionView AppImpl::mission() const {
  std::lock_guard lk(wf_mu_);
  return viewLocked();
}

Json AppImpl::factsheet() const {
  const auto& p = scenario_.vehicle;
  Json fp = Json::array();
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (const auto& v : p.footprint) {
    fp.push_back({v.x(), v.y()});
    xmin = std::min(xmin, v.x()), xmax = std::max(xmax, v.x()), ymin = std::min(ymin, v.y()), ymax = std::max(ymax, v.y());
  }
  return Json{{"typeSpecification",
               {{"seriesName", p.name}, {"agvKinematic", "bi-steerable"}, {"agvClass", "CARRIER"},
                {"localizationTypes", {"REFLECTOR"}}, {"navigationTypes", {"AUTONOMOUS"}}}},
              {"physicalParameters",
               {{"speedMax", p.limits.v_max}, {"speedMaxReverse", p.limits.v_reverse_max},
                {"accelerationMax", p.limits.a_max}, {"steeringAngleMax", p.limits.phi_max},
                {"steeringRateMax", p.limits.phi_rate_max}, {"wheelbase", p.wheelbase},
                {"trackWidth", p.track_width}, {"length", xmax - xmin}, {"width", ymax - ymin}}},
              {"vehicle",
               {{"name", p.name},
                {"coupling", {{"kind", p.coupling.kind == SteeringCoupling::Kind::kLinear ? "linear" : "table"},
                              {"k", p.coupling.k}}},
                {"footprint", fp},
                {"vehicleFromLaser", http::poseJson(p.vehicle_from_laser)}}},
              {"protocolFeatures", {{"controlPeriod", cfg_.control_period_s}, {"teleopDeadman", cfg_.teleop_deadman_s}}}};
}

Json AppImpl::mapJson(const MapMetadata& m, const std::optional<std::string>& active) {
  return Json{{"id", m.id},         {"name", m.name},           {"version", m.version},
              {"created", m.created}, {"active", active && *active == m.id}, {"resolution", m.resolution},
              {"width", m.width},   {"height", m.height},       {"origin", {{"x", m.origin.x()}, {"y", m.origin.y()}}},
              {"landmarks", m.landmarks}, {"checksum", m.checksum}};
}

Result<Json> AppImpl::listMaps() {
  const auto active = maps_.active();
  Json list = Json::array();
  for (const auto& m : maps_.list()) list.push_back(mapJson(m, active));
  return Json{{"maps", list}, {"active", active ? Json(*active) : Json(nullptr)}};
}

Result<Json> AppImpl::mapInfo(const std::string& id) {
  for (const auto& m : maps_.list()) {
    if (m.id == id) return mapJson(m, maps_.active());
  }
  return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
}

Result<Json> AppImpl::mapGrid(const std::string& id) {
  // Cached by id (+ the checksum of the loaded file); loading and checksumming the file happens once
  // per map revision, not per request. The file's size + mtime guard against a replaced file.
  std::error_code ec;
  const std::string path = maps_.pathOf(id);
  const auto size = std::filesystem::file_size(path, ec);
  const auto mtime = ec ? std::filesystem::file_time_type{} : std::filesystem::last_write_time(path, ec);
  if (ec) return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
  const std::uint64_t rev = maps_revision_.load();
  {
    std::lock_guard lk(grid_mu_);
    const auto it = grid_cache_.find(id);
    if (it != grid_cache_.end() && it->second.revision == rev && it->second.size == size && it->second.mtime == mtime) {
      grid_hits_.fetch_add(1, std::memory_order_relaxed);
      return *it->second.json;
    }
  }
  grid_misses_.fetch_add(1, std::memory_order_relaxed);
  auto m = maps_.get(id);
  if (!m && m.error().code == ErrorCode::kNotFound) return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
  if (!m) return m.error();
  std::vector<Vec2> lm;
  lm.reserve(m->landmarks.landmarks.size());
  for (const auto& l : m->landmarks.landmarks) lm.push_back(l.p);
  auto json = std::make_shared<const Json>(http::mapGridJson(id, m->obstacles, lm));
  {
    std::lock_guard lk(grid_mu_);
    if (maps_revision_.load() == rev) grid_cache_[id] = GridCacheEntry{m->meta.checksum, size, mtime, rev, json};
  }
  return *json;
}

Result<std::string> AppImpl::mapArchive(const std::string& id) {
  std::ifstream in(maps_.pathOf(id), std::ios::binary);
  if (!in) return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Result<Json> AppImpl::uploadMap(const std::string& id, const std::string& bytes) {
  auto m = decodeMap(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), "upload");
  if (!m) return m.error();
  m->meta.id = id;
  auto saved = maps_.save(std::move(*m));
  mapsChanged();
  if (!saved) return saved.error();
  return mapJson(*saved, maps_.active());
}

Result<http::MissionView> AppImpl::activateMap(const std::string& id) {
  std::lock_guard lk(wf_mu_);
  if (!wf_.allows(ev::ActivateMap{id})) return conflictLocked(ev::ActivateMap{id});
  auto m = maps_.get(id);
  if (!m) return m.error();
  if (auto st = maps_.activate(id); !st) return st.error();
  refreshActiveMap();
  mapsChanged();
  // The car stays where it is: localise on the map's landmarks from the current estimate (when
  // the map was made elsewhere, initPosition relocalises).
  slam_->localise(m->landmarks, std::nullopt);
  return applyLocked(ev::ActivateMap{id});
}

Status AppImpl::deleteMap(const std::string& id) {
  std::lock_guard lk(wf_mu_);
  const bool was_active = maps_.active() == id;
  if (was_active && !wf_.allows(ev::DeactivateMap{})) {
    return makeError(ErrorCode::kConflict, "map '" + id + "' is in use by the mission",
                     "state=" + std::string(mission::stateName(wf_.state())));
  }
  if (auto st = maps_.remove(id); !st) return st;
  refreshActiveMap();
  mapsChanged();
  if (was_active) (void)applyLocked(ev::DeactivateMap{});
  return okStatus();
}

Result<http::MissionView> AppImpl::startMapping() {
  std::lock_guard lk(wf_mu_);
  if (!wf_.allows(ev::StartMapping{})) return conflictLocked(ev::StartMapping{});
  slam_->startMapping();  // SLAM in mapping mode from the current pose; obstacle map at the SLAM pose
  return applyLocked(ev::StartMapping{});
}

Result<http::MissionView> AppImpl::stopMapping(const std::string& map_id, bool save, Json* map_out) {
  std::lock_guard lk(wf_mu_);
  if (!wf_.allows(ev::SaveMap{map_id})) return conflictLocked(ev::SaveMap{map_id});
  if (!save) {
    slam_->abortMapping();
    if (const auto active = maps_.active()) {
      if (auto m = maps_.get(*active)) slam_->localise(m->landmarks, std::nullopt);
    }
    return applyLocked(ev::AbortMapping{});
  }
  auto built = slam_->finishMapping();
  if (!built) return built.error();
  StoredMap m;
  m.meta.id = map_id;
  m.meta.name = map_id;
  m.landmarks = std::move(built->landmarks);
  m.obstacles = std::move(built->obstacles);
  auto saved = maps_.save(std::move(m));
  mapsChanged();
  if (!saved) return saved.error();
  if (auto st = maps_.activate(map_id); !st) return st.error();
  refreshActiveMap();
  if (map_out) *map_out = mapJson(*saved, maps_.active());
  return applyLocked(ev::SaveMap{map_id});
}

void AppImpl::planMission(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done) {
  std::unique_lock lk(wf_mu_);
  if (!wf_.allows(ev::SetGoal{goal})) return lk.unlock(), done(conflictLocked(ev::SetGoal{goal}));
  (void)applyLocked(ev::SetGoal{goal});
  lk.unlock();
  enqueuePlan(goal, seed, std::move(done));
}

void AppImpl::searchAgain(std::optional<std::uint64_t> seed, MissionDone done) {
  std::unique_lock lk(wf_mu_);
  if (!wf_.allows(ev::SearchAgain{}) || !wf_.snapshot().goal) return lk.unlock(), done(conflictLocked(ev::SearchAgain{}));
  const Pose2 goal = *wf_.snapshot().goal;
  lk.unlock();
  enqueuePlan(goal, seed ? seed : std::optional<std::uint64_t>(last_seed_ + 1), std::move(done), true);
}

double AppImpl::steerLagS() const {
  if (cfg_.steer_lag_s >= 0.0) return cfg_.steer_lag_s;
  return cfg_.vehicle == "sim" ? scenario_.sim.actuators.steer_tau : 0.0;
}

double AppImpl::speedLagS() const {
  if (cfg_.speed_lag_s >= 0.0) return cfg_.speed_lag_s;
  return cfg_.vehicle == "sim" ? scenario_.sim.actuators.speed_tau : 0.0;
}

MissionRunnerOptions AppImpl::runnerOptions(const Pose2& goal) const {
  MissionRunnerOptions opt;
  opt.goal = goal;
  opt.limits = limitTableFrom(model_->params().limits);
  opt.odometry_max_age_s = 4.0 * cfg_.control_period_s;
  opt.replan = cfg_.replan;
  opt.flat_law.steer_lead_s = steerLagS();
  opt.flat_law.speed_lead_s = speedLagS();
  opt.speed_servo.tau_s = speedLagS();  // the limiter's servo guard (command_limiter.hpp)
  opt.crowd_detour.enabled = cfg_.crowd_detour;
  opt.creep.enabled = cfg_.crowd_creep;
  opt.blind_zone.crowd_reverse_speed = cfg_.crowd_reverse_speed;
  return opt;
}

Result<http::MissionView> AppImpl::start() {
  std::lock_guard lk(wf_mu_);
  if (!wf_.allows(ev::Start{}) || !traj_) return conflictLocked(ev::Start{});
  PlannerCallback replan;
  if (cfg_.replan_enabled) replan = [this](const ReplanRequest& r) { postReplan(r); };
  auto runner = std::make_shared<MissionRunner>(model_, std::make_unique<WorkerLocaliser>(*slam_),
                                                runnerOptions(*wf_.snapshot().goal), sim_clock_, std::move(replan));
  // The static relief sees the map the path was planned on, never the replans' live overlays.
  if (cfg_.static_relief && plan_field_) runner->setStaticMap(plan_field_);
  runner->offerTrajectory(traj_);
  replans_ = 0;
  last_replan_.reset();
  replan_failed_.store(false);
  {
    std::lock_guard rk(runner_mu_);
    runner_active_ = runner;
    runner_pending_ = std::move(runner);
  }
  return applyLocked(ev::Start{});
}

Result<http::MissionView> AppImpl::cancel() {
  plan_cancel_.store(true);
  return simple(ev::Cancel{});
}

Status AppImpl::stop(const std::string& reason) {
  stop_stamp_.store(uptime());
  plan_cancel_.store(true);
  std::lock_guard lk(wf_mu_);
  (void)applyLocked(ev::Stop{reason});
  return okStatus();
}

Status AppImpl::initPosition(const Pose2& pose, const std::optional<std::string>& map_id) {
  if (map_id && maps_.active() != *map_id) {
    return makeError(ErrorCode::kConflict, "map '" + *map_id + "' is not the active map");
  }
  if (MissionWorkflow_isMoving()) return makeError(ErrorCode::kConflict, "cannot initialise the position while moving");
  // The operator's pose first; then a global relocalisation on the active map's landmarks refines
  // it when it agrees (within 3 m / 0.5 rad). Waits for at most ~2 scans.
  slam_->setPose(pose);
  if (!maps_.active()) return okStatus();
  auto r = slam_->relocalise(0.5);
  if (!r) {
    spdlog::info("initPosition: relocalisation unavailable ({}); using the given pose", r.error().message);
    return okStatus();
  }
  const double d = std::hypot(r->x - pose.x, r->y - pose.y);
  if (d > 3.0 || std::abs(angleDiff(r->theta, pose.theta)) > 0.5) {
    slam_->setPose(pose);
    spdlog::warn("initPosition: relocalisation ({:.2f}, {:.2f}) disagrees with the given pose by {:.2f} m; using the given pose",
                 r->x, r->y, d);
  }
  return okStatus();
}

Status AppImpl::teleop(double v, double phi) {
  const MissionState s = mission_state_.load();
  if (!teleopState(s)) {
    return makeError(ErrorCode::kConflict, "teleop is not available in state " + std::string(mission::stateName(s)),
                     "state=" + std::string(mission::stateName(s)));
  }
  std::lock_guard lk(teleop_mu_);
  teleop_ = Command{v, phi};
  teleop_stamp_ = uptime();
  return okStatus();
}

std::string AppImpl::metricsText() const {
  std::ostringstream o;
  o << "# HELP bisnav_tick_duration_seconds Control tick duration.\n# TYPE bisnav_tick_duration_seconds summary\n";
  o << "bisnav_tick_duration_seconds{quantile=\"0.5\"} " << tick_s_.quantile(0.5) << "\n";
  o << "bisnav_tick_duration_seconds{quantile=\"0.99\"} " << tick_s_.quantile(0.99) << "\n";
  o << "bisnav_tick_duration_seconds_count " << tick_s_.count() << "\n";
  o << "# HELP bisnav_tick_jitter_seconds Lateness of the tick start vs its deadline.\n# TYPE bisnav_tick_jitter_seconds summary\n";
  o << "bisnav_tick_jitter_seconds{quantile=\"0.99\"} " << jitter_s_.quantile(0.99) << "\n";
  o << "# TYPE bisnav_ticks_total counter\nbisnav_ticks_total " << ticks_.load() << "\n";
  o << "# TYPE bisnav_ticks_missed_total counter\nbisnav_ticks_missed_total " << missed_.load() << "\n";
  o << "# HELP bisnav_control_realtime 1 when the control thread runs SCHED_FIFO.\n# TYPE bisnav_control_realtime gauge\n";
  o << "bisnav_control_realtime " << (realtime_.load() ? 1 : 0) << "\n";
  o << "# HELP bisnav_stop_latency_seconds Stop request to stop command on the vehicle port.\n"
       "# TYPE bisnav_stop_latency_seconds summary\n";
  o << "bisnav_stop_latency_seconds{quantile=\"0.99\"} " << stop_latency_s_.quantile(0.99) << "\n";
  o << "bisnav_stop_latency_seconds_count " << stop_latency_s_.count() << "\n";
  const auto f = telemetry();
  o << "# TYPE bisnav_control_mode gauge\n";
  for (const char* m : {"idle", "manual", "flat", "ttb", "frozen", "stop"}) {
    o << "bisnav_control_mode{mode=\"" << m << "\"} " << ((f && f->control_mode == m) ? 1 : 0) << "\n";
  }
  o << "# TYPE bisnav_mission_state gauge\n";
  const MissionState cur = mission_state_.load();
  for (int i = 0; i <= static_cast<int>(MissionState::kStopped); ++i) {
    const auto s = static_cast<MissionState>(i);
    o << "bisnav_mission_state{state=\"" << mission::stateName(s) << "\"} " << (s == cur ? 1 : 0) << "\n";
  }
  o << "# TYPE bisnav_ws_frames_serialised_total counter\nbisnav_ws_frames_serialised_total " << hub_->framesSerialised() << "\n";
  o << "# HELP bisnav_replans_total Replan requests of the MissionRunner and their outcome.\n# TYPE bisnav_replans_total counter\n";
  o << "bisnav_replans_total{result=\"requested\"} " << replans_requested_.load() << "\n";
  o << "bisnav_replans_total{result=\"switched\"} " << replans_switched_.load() << "\n";
  o << "bisnav_replans_total{result=\"failed\"} " << replans_failed_.load() << "\n";
  o << "bisnav_replans_total{result=\"dropped\"} " << replans_dropped_.load() << "\n";
  o << "# TYPE bisnav_replan_planning_seconds summary\n";
  o << "bisnav_replan_planning_seconds{quantile=\"0.5\"} " << replan_time_s_.quantile(0.5) << "\n";
  o << "bisnav_replan_planning_seconds{quantile=\"0.99\"} " << replan_time_s_.quantile(0.99) << "\n";
  o << "bisnav_replan_planning_seconds_count " << replan_time_s_.count() << "\n";
  o << "# TYPE bisnav_map_grid_cache_total counter\n";
  o << "bisnav_map_grid_cache_total{result=\"hit\"} " << grid_hits_.load() << "\n";
  o << "bisnav_map_grid_cache_total{result=\"miss\"} " << grid_misses_.load() << "\n";
  o << "# TYPE bisnav_vehicle_send_failures_total counter\nbisnav_vehicle_send_failures_total " << send_failures_.load() << "\n";
  backend_->metrics(o);
  return o.str();
}

http::MissionView AppImpl::viewLocked() const {
  http::MissionView v;
  v.snapshot = wf_.snapshot();
  for (auto n : wf_.allowedEvents()) v.allowed.emplace_back(n);
  v.path = path_;
  v.replans = replans_;
  v.last_replan = last_replan_;
  return v;
}

Error AppImpl::conflictLocked(const mission::MissionEvent& e) const {
  mission::MissionWorkflow copy = wf_;
  auto r = copy.apply(e, uptime());
  if (!r) return r.error();
  return makeError(ErrorCode::kConflict, "cannot " + std::string(mission::eventName(e)) + " now",
                   "state=" + std::string(mission::stateName(wf_.state())));
}

Result<http::MissionView> AppImpl::applyLocked(const mission::MissionEvent& e) {
  auto r = wf_.apply(e, uptime());
  if (!r) return r.error();
  mission_state_.store(*r);
  if (*r == MissionState::kMapReady || *r == MissionState::kStopped || *r == MissionState::kIdle ||
      *r == MissionState::kPaused || *r == MissionState::kMapping || *r == MissionState::kGoalSet) {
    if (*r != MissionState::kPaused) {
      std::lock_guard rk(runner_mu_);
      runner_clear_ = true;
      runner_pending_.reset();
      runner_active_.reset();
    }
  }
  if (*r == MissionState::kMapReady || *r == MissionState::kIdle || *r == MissionState::kGoalSet ||
      *r == MissionState::kMapping) {
    if (*r != MissionState::kGoalSet) path_.reset(), traj_.reset();
  }
  return viewLocked();
}

Result<http::MissionView> AppImpl::simple(const mission::MissionEvent& e) {
  std::lock_guard lk(wf_mu_);
  return applyLocked(e);
}

}  // namespace bisnav::detail
