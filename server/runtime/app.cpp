#include "server/runtime/app.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/thread_pool.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "drivers/sim/simulation.hpp"
#include "navigation/core/angle.hpp"
#include "navigation/mapping/distance_field.hpp"
#include "navigation/mapping/obstacle_map.hpp"
#include "navigation/planning/planner.hpp"
#include "server/http/api_routes.hpp"
#include "server/http/listener.hpp"
#include "server/http/map_grid_json.hpp"
#include "server/http/status_json.hpp"
#include "server/runtime/map_store.hpp"
#include "server/runtime/mission_runner.hpp"
#include "server/runtime/scenario_config.hpp"
#include "server/runtime/slam_worker.hpp"
#include "server/ws/telemetry_hub.hpp"
#include "server/ws/websocket_session.hpp"

namespace bisnav {
namespace {

namespace net = boost::asio;
using http::Json;
using mission::MissionState;
namespace ev = mission::ev;

// Fixed-size ring of samples for quantiles (no allocation on the control thread).
class SampleRing {
 public:
  void add(double v) {
    std::lock_guard lk(mu_);
    buf_[n_ % buf_.size()] = v;
    ++n_;
  }
  double quantile(double q) const {
    std::vector<double> v;
    {
      std::lock_guard lk(mu_);
      v.assign(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(std::min<std::size_t>(n_, buf_.size())));
    }
    if (v.empty()) return 0.0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  }
  std::size_t count() const {
    std::lock_guard lk(mu_);
    return n_;
  }

 private:
  mutable std::mutex mu_;
  std::array<double, 4096> buf_{};
  std::size_t n_ = 0;
};

struct PlanJob {
  Pose2 goal;
  VehicleState start;
  std::uint64_t seed = 1;
  http::ApiBackend::MissionDone done;
};

Error planError(const PlanResult& r) {
  const std::string msg = std::string(planStatusName(r.status)) + ": " + r.message;
  switch (r.status) {
    case PlanStatus::kInvalidStart:
    case PlanStatus::kInvalidGoal: return makeError(ErrorCode::kInvalidArgument, msg);
    case PlanStatus::kTimeout: return makeError(ErrorCode::kTimeout, msg);
    case PlanStatus::kCancelled: return makeError(ErrorCode::kCancelled, msg);
    default: return makeError(ErrorCode::kNotFound, msg);
  }
}

// The MissionRunner's Localiser port on bisnavd: the SLAM worker's latest map_from_odom (a copy
// under a short mutex, no allocation) composed with the current dead-reckoned pose.
class WorkerLocaliser final : public Localiser {
 public:
  explicit WorkerLocaliser(const SlamWorker& w) : w_(w) {}
  const char* name() const override { return "slam-worker"; }
  Pose2 update(const OdometrySample&, const OdometryPose& p, const LaserScan*) override {
    return w_.estimate().map_from_odom * p.odom_from_vehicle;
  }

 private:
  const SlamWorker& w_;
};

bool teleopState(MissionState s) {
  return s == MissionState::kIdle || s == MissionState::kMapping || s == MissionState::kMapReady ||
         s == MissionState::kArrived || s == MissionState::kStopped || s == MissionState::kGoalSet ||
         s == MissionState::kPathProposed || s == MissionState::kValidated;
}

class AppImpl final : public App, public http::ApiBackend {
 public:
  AppImpl(ServerConfig cfg, ScenarioConfig sc, std::shared_ptr<const VehicleModel> model,
          std::shared_ptr<const sim::World> world, http::AuthStore auth)
      : cfg_(std::move(cfg)),
        scenario_(std::move(sc)),
        model_(std::move(model)),
        sim_(std::make_unique<sim::Simulation>(world, model_, scenario_.sim)),
        maps_(cfg_.maps_dir),
        auth_(std::move(auth)),
        sessions_(std::chrono::seconds(static_cast<long>(cfg_.session_ttl_h * 3600))),
        limiter_(cfg_.login_max_failures, std::chrono::seconds(cfg_.login_window_s)),
        statics_(http::StaticFiles::load(cfg_.web_root)),
        server_(std::make_shared<http::ServerContext>()),
        t0_(std::chrono::steady_clock::now()) {
    slam_ = std::make_unique<SlamWorker>(model_, SlamWorkerOptions{}, scenario_.sim.initial.pose());
    auto& L = server_->limits;
    L.max_connections = cfg_.max_connections;
    L.read_timeout = std::chrono::seconds(cfg_.read_timeout_s);
    L.idle_timeout = std::chrono::seconds(cfg_.idle_timeout_s);
    L.upload_bytes = static_cast<std::size_t>(cfg_.upload_limit_mb) << 20;
    L.ws_queue = static_cast<std::size_t>(cfg_.ws_queue);
    server_->allowed_origins = cfg_.allowed_origins;
    server_->now = [this] { return uptime(); };
    services_.server = server_;
    services_.auth = &auth_;
    services_.sessions = &sessions_;
    services_.limiter = &limiter_;
    services_.lease = &lease_;
    services_.backend = this;
    services_.statics = &statics_;
    services_.setup = &setup_;
    services_.serial = scenario_.vehicle.name + "-sim";
    services_.run_blocking = [this](std::function<void()> job) { net::post(auth_pool_, std::move(job)); };
    services_.audit = spdlog::get("audit");
    http::addApiRoutes(services_);
    hub_ = std::make_shared<ws::TelemetryHub>(ioc_, services_);
    server_->on_upgrade = ws::makeUpgradeHandler(services_, hub_);
    if (auto active = maps_.active()) {
      (void)wf_.apply(ev::ActivateMap{*active}, 0.0);
      mission_state_.store(wf_.state());
      if (auto m = maps_.get(*active)) slam_->localise(m->landmarks, std::nullopt);
    }
  }

  ~AppImpl() override {
    shutdownWorkers();
    auth_pool_.join();
  }

  // ------------------------------------------------------------------ App
  int run() override {
    auto l = http::Listener::create(ioc_, cfg_.address, static_cast<unsigned short>(cfg_.port), server_);
    if (!l) {
      spdlog::error("{}", l.error().toString());
      return 1;
    }
    listener_ = *l;
    listener_->run();
    if (auth_.empty()) {
      const std::string token = http::randomHex(16);
      setup_.set(token);
      spdlog::warn("no users yet: POST /api/v1/auth/setup with this one-time setup token, or run bisnavd --set-password");
      std::fprintf(stderr, "setup token: %s\n", token.c_str());
    }
    std::printf("bisnavd listening on http://%s:%u\n", cfg_.address.c_str(), listener_->port());
    std::fflush(stdout);
    spdlog::info("bisnavd {} listening on http://{}:{} (backend {}, scenario {}, UI: {})", BISNAV_VERSION, cfg_.address,
                 listener_->port(), cfg_.backend, scenario_.name, statics_.hasUi() ? "built" : "placeholder");
    net::signal_set signals(ioc_, SIGINT, SIGTERM);
    signals.async_wait([this](const boost::system::error_code& ec, int sig) {
      if (!ec) {
        spdlog::info("signal {}: stopping the car, then shutting down", sig);
        requestStop();
      }
    });
    control_thread_ = std::thread([this] { controlLoop(); });
    planner_thread_ = std::thread([this] { plannerLoop(); });
    ioc_.run();
    shutdownWorkers();
    spdlog::info("bisnavd stopped");
    return 0;
  }

  void requestStop() override { stopping_.store(true); }

  // ------------------------------------------------------------------ ApiBackend: reads
  std::string backendName() const override { return cfg_.backend; }
  double uptime() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  std::shared_ptr<const http::TelemetryFrame> telemetry() const override {
    std::lock_guard lk(frame_mu_);
    return frame_;
  }
  http::MissionView mission() const override {
    std::lock_guard lk(wf_mu_);
    return viewLocked();
  }
  Json factsheet() const override {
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

  // ------------------------------------------------------------------ maps
  static Json mapJson(const MapMetadata& m, const std::optional<std::string>& active) {
    return Json{{"id", m.id},         {"name", m.name},           {"version", m.version},
                {"created", m.created}, {"active", active && *active == m.id}, {"resolution", m.resolution},
                {"width", m.width},   {"height", m.height},       {"origin", {{"x", m.origin.x()}, {"y", m.origin.y()}}},
                {"landmarks", m.landmarks}, {"checksum", m.checksum}};
  }
  Result<Json> listMaps() override {
    const auto active = maps_.active();
    Json list = Json::array();
    for (const auto& m : maps_.list()) list.push_back(mapJson(m, active));
    return Json{{"maps", list}, {"active", active ? Json(*active) : Json(nullptr)}};
  }
  Result<Json> mapInfo(const std::string& id) override {
    for (const auto& m : maps_.list()) {
      if (m.id == id) return mapJson(m, maps_.active());
    }
    return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
  }
  Result<Json> mapGrid(const std::string& id) override {
    auto m = maps_.get(id);
    if (!m && m.error().code == ErrorCode::kNotFound) return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
    if (!m) return m.error();
    std::vector<Vec2> lm;
    lm.reserve(m->landmarks.landmarks.size());
    for (const auto& l : m->landmarks.landmarks) lm.push_back(l.p);
    return http::mapGridJson(id, m->obstacles, lm);
  }
  Result<std::string> mapArchive(const std::string& id) override {
    std::ifstream in(maps_.pathOf(id), std::ios::binary);
    if (!in) return makeError(ErrorCode::kNotFound, "no map '" + id + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  Result<Json> uploadMap(const std::string& id, const std::string& bytes) override {
    auto m = decodeMap(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), "upload");
    if (!m) return m.error();
    m->meta.id = id;
    auto saved = maps_.save(std::move(*m));
    if (!saved) return saved.error();
    return mapJson(*saved, maps_.active());
  }
  Result<http::MissionView> activateMap(const std::string& id) override {
    std::lock_guard lk(wf_mu_);
    if (!wf_.allows(ev::ActivateMap{id})) return conflictLocked(ev::ActivateMap{id});
    auto m = maps_.get(id);
    if (!m) return m.error();
    if (auto st = maps_.activate(id); !st) return st.error();
    // The car stays where it is: localise on the map's landmarks from the current estimate (when
    // the map was made elsewhere, initPosition relocalises).
    slam_->localise(m->landmarks, std::nullopt);
    return applyLocked(ev::ActivateMap{id});
  }
  Status deleteMap(const std::string& id) override {
    std::lock_guard lk(wf_mu_);
    const bool was_active = maps_.active() == id;
    if (was_active && !wf_.allows(ev::DeactivateMap{})) {
      return makeError(ErrorCode::kConflict, "map '" + id + "' is in use by the mission",
                       "state=" + std::string(mission::stateName(wf_.state())));
    }
    if (auto st = maps_.remove(id); !st) return st;
    if (was_active) (void)applyLocked(ev::DeactivateMap{});
    return okStatus();
  }

  // ------------------------------------------------------------------ workflow
  Result<http::MissionView> startMapping() override {
    std::lock_guard lk(wf_mu_);
    if (!wf_.allows(ev::StartMapping{})) return conflictLocked(ev::StartMapping{});
    slam_->startMapping();  // SLAM in mapping mode from the current pose; obstacle map at the SLAM pose
    return applyLocked(ev::StartMapping{});
  }
  Result<http::MissionView> stopMapping(const std::string& map_id, bool save, Json* map_out) override {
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
    if (!saved) return saved.error();
    if (auto st = maps_.activate(map_id); !st) return st.error();
    if (map_out) *map_out = mapJson(*saved, maps_.active());
    return applyLocked(ev::SaveMap{map_id});
  }
  void planMission(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done) override {
    std::unique_lock lk(wf_mu_);
    if (!wf_.allows(ev::SetGoal{goal})) return lk.unlock(), done(conflictLocked(ev::SetGoal{goal}));
    (void)applyLocked(ev::SetGoal{goal});
    lk.unlock();
    enqueuePlan(goal, seed, std::move(done));
  }
  void searchAgain(std::optional<std::uint64_t> seed, MissionDone done) override {
    std::unique_lock lk(wf_mu_);
    if (!wf_.allows(ev::SearchAgain{}) || !wf_.snapshot().goal) return lk.unlock(), done(conflictLocked(ev::SearchAgain{}));
    const Pose2 goal = *wf_.snapshot().goal;
    lk.unlock();
    enqueuePlan(goal, seed ? seed : std::optional<std::uint64_t>(last_seed_ + 1), std::move(done), true);
  }
  Result<http::MissionView> accept() override { return simple(ev::Accept{}); }
  Result<http::MissionView> start() override {
    std::lock_guard lk(wf_mu_);
    if (!wf_.allows(ev::Start{}) || !traj_) return conflictLocked(ev::Start{});
    MissionRunnerOptions opt;
    opt.goal = *wf_.snapshot().goal;
    opt.limits = limitTableFrom(model_->params().limits);
    opt.odometry_max_age_s = 4.0 * cfg_.control_period_s;
    auto runner = std::make_shared<MissionRunner>(model_, std::make_unique<WorkerLocaliser>(*slam_), opt, sim_clock_);
    runner->offerTrajectory(traj_);
    {
      std::lock_guard rk(runner_mu_);
      runner_pending_ = std::move(runner);
    }
    return applyLocked(ev::Start{});
  }
  Result<http::MissionView> pause() override { return simple(ev::Pause{}); }
  Result<http::MissionView> resume() override { return simple(ev::Resume{}); }
  Result<http::MissionView> cancel() override {
    plan_cancel_.store(true);
    return simple(ev::Cancel{});
  }
  Status stop(const std::string& reason) override {
    stop_stamp_.store(uptime());
    plan_cancel_.store(true);
    std::lock_guard lk(wf_mu_);
    (void)applyLocked(ev::Stop{reason});
    return okStatus();
  }
  Status initPosition(const Pose2& pose, const std::optional<std::string>& map_id) override {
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
  Status teleop(double v, double phi) override {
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

  std::string metricsText() const override {
    std::ostringstream o;
    o << "# HELP bisnav_tick_duration_seconds Control tick duration.\n# TYPE bisnav_tick_duration_seconds summary\n";
    o << "bisnav_tick_duration_seconds{quantile=\"0.5\"} " << tick_s_.quantile(0.5) << "\n";
    o << "bisnav_tick_duration_seconds{quantile=\"0.99\"} " << tick_s_.quantile(0.99) << "\n";
    o << "bisnav_tick_duration_seconds_count " << tick_s_.count() << "\n";
    o << "# HELP bisnav_tick_jitter_seconds Lateness of the tick start vs its deadline.\n# TYPE bisnav_tick_jitter_seconds summary\n";
    o << "bisnav_tick_jitter_seconds{quantile=\"0.99\"} " << jitter_s_.quantile(0.99) << "\n";
    o << "# TYPE bisnav_ticks_total counter\nbisnav_ticks_total " << ticks_.load() << "\n";
    o << "# TYPE bisnav_ticks_missed_total counter\nbisnav_ticks_missed_total " << missed_.load() << "\n";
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
    return o.str();
  }

 private:
  bool MissionWorkflow_isMoving() const { return mission::MissionWorkflow::isMoving(mission_state_.load()) && mission_state_.load() != MissionState::kMapping; }

  http::MissionView viewLocked() const {
    http::MissionView v;
    v.snapshot = wf_.snapshot();
    for (auto n : wf_.allowedEvents()) v.allowed.emplace_back(n);
    v.path = path_;
    return v;
  }
  Error conflictLocked(const mission::MissionEvent& e) const {
    mission::MissionWorkflow copy = wf_;
    auto r = copy.apply(e, uptime());
    if (!r) return r.error();
    return makeError(ErrorCode::kConflict, "cannot " + std::string(mission::eventName(e)) + " now",
                     "state=" + std::string(mission::stateName(wf_.state())));
  }
  Result<http::MissionView> applyLocked(const mission::MissionEvent& e) {
    auto r = wf_.apply(e, uptime());
    if (!r) return r.error();
    mission_state_.store(*r);
    if (*r == MissionState::kMapReady || *r == MissionState::kStopped || *r == MissionState::kIdle ||
        *r == MissionState::kPaused || *r == MissionState::kMapping || *r == MissionState::kGoalSet) {
      if (*r != MissionState::kPaused) {
        std::lock_guard rk(runner_mu_);
        runner_clear_ = true;
        runner_pending_.reset();
      }
    }
    if (*r == MissionState::kMapReady || *r == MissionState::kIdle || *r == MissionState::kGoalSet ||
        *r == MissionState::kMapping) {
      if (*r != MissionState::kGoalSet) path_.reset(), traj_.reset();
    }
    return viewLocked();
  }
  Result<http::MissionView> simple(const mission::MissionEvent& e) {
    std::lock_guard lk(wf_mu_);
    return applyLocked(e);
  }

  // ------------------------------------------------------------------ planner worker
  void enqueuePlan(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done, bool again = false) {
    std::unique_lock lk(wf_mu_);
    const mission::MissionEvent e = again ? mission::MissionEvent(ev::SearchAgain{}) : mission::MissionEvent(ev::PlanStarted{});
    if (!wf_.allows(e)) return lk.unlock(), done(conflictLocked(e));
    (void)applyLocked(e);
    lk.unlock();
    PlanJob job;
    job.goal = goal;
    job.seed = seed.value_or(1);
    job.done = std::move(done);
    if (const auto f = telemetry()) job.start = VehicleState{f->pose.x, f->pose.y, f->pose.theta, f->phi_front, 0.0};
    std::lock_guard jk(job_mu_);
    plan_cancel_.store(false);
    job_ = std::move(job);
    job_cv_.notify_one();
  }

  Result<std::shared_ptr<const DistanceField>> fieldForActiveMap() {
    const auto active = maps_.active();
    if (!active) return makeError(ErrorCode::kConflict, "no active map");
    if (field_ && field_id_ == *active) return field_;
    auto m = maps_.get(*active);
    if (!m) return m.error();
    field_ = std::make_shared<const DistanceField>(buildDistanceField(m->obstacles));
    field_id_ = *active;
    return field_;
  }

  void plannerLoop() {
    for (;;) {
      PlanJob job;
      {
        std::unique_lock lk(job_mu_);
        job_cv_.wait(lk, [this] { return job_.has_value() || workers_stop_; });
        if (workers_stop_) return;
        job = std::move(*job_);
        job_.reset();
      }
      auto field = fieldForActiveMap();
      Result<http::MissionView> out = makeError(ErrorCode::kInternal, "planner did not run");
      if (!field) {
        std::lock_guard lk(wf_mu_);
        (void)wf_.apply(ev::PlanFailed{field.error().message}, uptime());
        mission_state_.store(wf_.state());
        out = field.error();
      } else {
        PlannerOptions po;
        const auto& lim = scenario_.vehicle.limits;
        po.budget_s = cfg_.planner_budget_s;
        po.dt = cfg_.control_period_s;
        po.v_max = lim.v_max * 0.5, po.v_reverse_max = lim.v_reverse_max * 0.5, po.a_max = lim.a_max * 0.5;
        po.j_max = lim.j_max, po.a_lat_max = lim.a_lat_max * 0.5, po.phi_rate_max = lim.phi_rate_max * 0.8;
        const Planner planner(model_, *field, po);
        PlanRequest req;
        req.start = job.start;
        req.goal = job.goal;
        req.seed = job.seed;
        req.cancel = &plan_cancel_;
        const PlanResult r = planner.plan(req);
        std::lock_guard lk(wf_mu_);
        last_seed_ = job.seed;
        if (wf_.state() != MissionState::kPlanning) {
          out = makeError(ErrorCode::kCancelled, "planning was cancelled", "state=" + std::string(mission::stateName(wf_.state())));
        } else if (r.status != PlanStatus::kExact) {
          (void)wf_.apply(ev::PlanFailed{r.message}, uptime());
          mission_state_.store(wf_.state());
          out = planError(r);
        } else {
          auto traj = std::make_shared<Trajectory>(r.trajectory);
          auto path = std::make_shared<http::PathSummary>();
          path->path_id = "p-" + std::to_string(next_path_id_++);
          path->length = r.length_m;
          path->duration = traj->duration();
          path->cusps = r.cusps;
          path->planning_time = r.time_ms / 1000.0;
          path->seed = job.seed;
          for (const auto& s : traj->samples) path->points.push_back({s.state.x, s.state.y, s.state.theta, s.state.v});
          traj_ = traj;
          path_ = path;
          out = applyLocked(ev::PlanReady{path->path_id});
        }
      }
      job.done(std::move(out));
    }
  }

  // ------------------------------------------------------------------ control thread
  void controlLoop() {
    const double dt = cfg_.control_period_s;
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(dt));
    auto next = std::chrono::steady_clock::now();
    std::shared_ptr<MissionRunner> runner;
    double handled_stop = stop_stamp_.load();
    double shutdown_since = -1.0;
    std::string mode = "idle", reason = "start";
    double mode_since = 0.0;
    for (std::uint64_t seq = 1;; ++seq) {
      std::this_thread::sleep_until(next);
      const auto t_start = std::chrono::steady_clock::now();
      jitter_s_.add(std::chrono::duration<double>(t_start - next).count());
      next += period;
      if (t_start > next) {  // a whole period late: count and re-anchor (no catch-up bursts)
        missed_.fetch_add(static_cast<std::uint64_t>((t_start - next) / period) + 1);
        next = t_start + period;
      }
      const double now = uptime();
      {
        std::lock_guard rk(runner_mu_);
        if (runner_clear_) runner.reset(), runner_clear_ = false;
        if (runner_pending_) runner = std::move(runner_pending_);
      }
      const MissionState ms = mission_state_.load();
      {
        const auto& new_scans = sim_->newScans();
        sim_clock_.set(sim_->time());  // the runner's and the SLAM worker's time base: stamps are sim time
        slam_->post(sim_->time(), sim_->odometry(), sim_->odometryPose().odom_from_vehicle,
                    new_scans.empty() ? nullptr : new_scans.back());
      }
      Command cmd = Command::stop(sim_->trueState().phi);
      std::string new_mode = "idle", new_reason;
      const double stop_at = stop_stamp_.load();
      if (stopping_.load()) {
        new_mode = "stop", new_reason = "shutdown";
        if (shutdown_since < 0) shutdown_since = now;
      } else if (ms == MissionState::kExecuting && runner) {
        runner->requestDistribution(hub_->avoidanceWanted());
        const auto& scans = sim_->newScans();
        cmd = runner->tick(dt, sim_->odometry(), sim_->odometryPose(), scans.empty() ? nullptr : scans.back().get());
        const TickTelemetry& tt = runner->lastTelemetry();
        new_mode = tt.stop != StopReason::kNone ? "stop" : std::string(controlModeName(tt.mode));
        new_reason = tt.stop != StopReason::kNone ? stopReasonName(tt.stop) : std::string(switchReasonName(tt.last_switch));
        if (runner->arrived()) {
          std::lock_guard lk(wf_mu_);
          if (wf_.state() == MissionState::kExecuting) (void)applyLocked(ev::Arrive{});
        }
      } else if (teleopState(ms)) {
        Command tc;
        double tstamp;
        {
          std::lock_guard lk(teleop_mu_);
          tc = teleop_, tstamp = teleop_stamp_;
        }
        if (tstamp > stop_at && now - tstamp <= cfg_.teleop_deadman_s) {
          const auto& lim = scenario_.vehicle.limits;
          cmd = Command{std::clamp(tc.v, -lim.v_reverse_max, lim.v_max), std::clamp(tc.phi, -lim.phi_max, lim.phi_max)};
          new_mode = "manual";
        } else if (tstamp > 0 && tstamp > stop_at && now - tstamp > cfg_.teleop_deadman_s && tstamp > now - 5.0) {
          new_mode = "stop", new_reason = "teleop dead-man: no joystick message for " +
                                          std::to_string(static_cast<int>(cfg_.teleop_deadman_s * 1000)) + " ms";
        }
      } else if (ms == MissionState::kPaused) {
        new_mode = "stop", new_reason = "paused";
      }
      if (stop_at > handled_stop && std::abs(cmd.v) == 0.0) {
        stop_latency_s_.add(std::max(0.0, uptime() - stop_at));
        handled_stop = stop_at;
      }
      sim_->step(cmd, dt);  // the vehicle port of the simulator backend
      if (new_mode != mode || new_reason != reason) mode = new_mode, reason = new_reason, mode_since = now;
      publish(seq, now, cmd, mode, mode_since, reason, ms, t_start,
              ms == MissionState::kExecuting && runner ? &runner->lastTelemetry() : nullptr);
      ticks_.fetch_add(1);
      if (shutdown_since >= 0 && (std::abs(sim_->trueState().v) < 0.01 || now - shutdown_since > 3.0)) break;
    }
    spdlog::info("control: vehicle stopped (v = {:.3f} m/s); control thread ends", sim_->trueState().v);
    net::post(ioc_, [this] {
      if (listener_) listener_->stop();
      ioc_.stop();
    });
  }

  void publish(std::uint64_t seq, double now, const Command& cmd, const std::string& mode, double mode_since,
               const std::string& reason, MissionState /*ms*/, std::chrono::steady_clock::time_point t_start,
               const TickTelemetry* tt) {
    auto f = std::make_shared<http::TelemetryFrame>();
    const OdometryPose& op = sim_->odometryPose();
    const SlamEstimate est = slam_->estimate();
    const Pose2 mfo = est.map_from_odom;
    const VehicleState& truth = sim_->trueState();
    f->seq = seq;
    f->t = now;
    f->pose = mfo * op.odom_from_vehicle;
    f->v = truth.v;
    f->omega = 0.0;
    f->phi_front = truth.phi;
    f->phi_rear = sim_->phiRear();
    f->command = cmd;
    f->control_mode = mode;
    f->mode_since = mode_since;
    f->mode_reason = reason;
    f->position_initialized = est.initialized;
    f->localization_score = est.score;
    if (tt) {
      f->nominal = Pose2{tt->nominal.x(), tt->nominal.y(), 0.0};  // H*(tau), the flat output point
      f->planned = tt->desired;
      std::array<double, 8> sec{};
      const int n = std::max(1, tt->sector_count);
      for (int k = 0; k < 8; ++k) {  // 8 display sectors from the runner's sectors (min over each eighth)
        double d = 1e9;
        for (int i = k * n / 8; i < std::max(k * n / 8 + 1, (k + 1) * n / 8) && i < n; ++i) d = std::min(d, tt->sectors[static_cast<std::size_t>(i)]);
        sec[static_cast<std::size_t>(k)] = d;
      }
      f->sectors = sec;
      if (tt->has_distribution) {
        auto av = std::make_shared<http::AvoidanceView>();
        const auto& lim = scenario_.vehicle.limits;
        av->v_cells = tt->dist_v, av->phi_cells = tt->dist_phi;
        av->v_min = -lim.v_reverse_max, av->v_max = lim.v_max, av->phi_min = -lim.phi_max, av->phi_max = lim.phi_max;
        av->values.assign(tt->distribution.begin(), tt->distribution.begin() + tt->dist_v * tt->dist_phi);
        av->desired = tt->desired;
        av->fused = tt->avoided;
        f->avoidance = std::move(av);
      }
    }
    f->map_id = maps_.active().value_or("");
    f->scan = sim_->latestScan();
    f->scan_is_new = !sim_->newScans().empty();
    for (const auto& p : sim_->pedestrians()) {
      f->pedestrians.push_back({p.id, p.position.x(), p.position.y(), p.velocity.x(), p.velocity.y()});
    }
    f->period_ms = cfg_.control_period_s * 1000.0;
    f->missed_ticks = missed_.load();
    f->mission_revision = 0;
    const double tick = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    f->tick_ms = tick * 1000.0;
    tick_s_.add(tick);
    {
      std::lock_guard lk(frame_mu_);
      frame_ = std::move(f);
    }
    hub_->notify();
  }

  void shutdownWorkers() {
    stopping_.store(true);
    {
      std::lock_guard a(job_mu_);
      workers_stop_ = true;
      plan_cancel_.store(true);
    }
    job_cv_.notify_all();
    if (control_thread_.joinable()) control_thread_.join();
    if (planner_thread_.joinable()) planner_thread_.join();
  }

  ServerConfig cfg_;
  ScenarioConfig scenario_;
  std::shared_ptr<const VehicleModel> model_;
  std::unique_ptr<sim::Simulation> sim_;  // control thread only
  MapStore maps_;
  ManualClock sim_clock_;  // = sim_->time(), set by the control thread each tick (odometry/scan stamps)
  http::AuthStore auth_;
  http::SessionStore sessions_;
  http::LoginRateLimiter limiter_;
  http::ControlLease lease_;
  http::SetupToken setup_;
  http::StaticFiles statics_;
  std::shared_ptr<http::ServerContext> server_;
  http::ApiServices services_;
  net::io_context ioc_{1};
  net::thread_pool auth_pool_{1};
  std::shared_ptr<ws::TelemetryHub> hub_;
  std::shared_ptr<http::Listener> listener_;
  std::chrono::steady_clock::time_point t0_;
  std::thread control_thread_, planner_thread_;
  std::atomic<bool> stopping_{false};

  mutable std::mutex frame_mu_;
  std::shared_ptr<const http::TelemetryFrame> frame_;
  std::mutex teleop_mu_;
  Command teleop_;
  double teleop_stamp_ = -1e9;
  std::atomic<double> stop_stamp_{-1e9};

  mutable std::mutex wf_mu_;
  mission::MissionWorkflow wf_;
  std::atomic<MissionState> mission_state_{MissionState::kIdle};
  std::shared_ptr<const http::PathSummary> path_;
  std::shared_ptr<const Trajectory> traj_;
  std::uint64_t next_path_id_ = 1;
  std::uint64_t last_seed_ = 1;

  std::mutex runner_mu_;
  std::shared_ptr<MissionRunner> runner_pending_;
  bool runner_clear_ = false;

  std::unique_ptr<SlamWorker> slam_;  // localisation + mapping (its own thread)

  std::mutex job_mu_;
  std::condition_variable job_cv_;
  std::optional<PlanJob> job_;
  std::atomic<bool> plan_cancel_{false};
  bool workers_stop_ = false;
  std::shared_ptr<const DistanceField> field_;  // planner thread only
  std::string field_id_;


  SampleRing tick_s_, jitter_s_, stop_latency_s_;
  std::atomic<std::uint64_t> ticks_{0}, missed_{0};
};

}  // namespace

Result<std::unique_ptr<App>> App::create(const ServerConfig& cfg) {
  auto sc = loadScenarioFile(cfg.scenario_file);
  if (!sc) return sc.error();
  auto model = VehicleModel::create(sc->vehicle);
  if (!model) return model.error();
  auto world = sim::World::create(sc->world);
  if (!world) return world.error();
  auto auth = http::AuthStore::open(cfg.users_file);
  if (!auth) return auth.error();
  if (!spdlog::get("audit")) spdlog::stderr_color_mt("audit");
  return std::unique_ptr<App>(new AppImpl(cfg, std::move(*sc), *model, *world, std::move(*auth)));
}

int setPasswordCommand(const ServerConfig& cfg, const std::string& user, const std::string& role_name) {
  const auto role = http::roleFromName(role_name);
  if (!role || !http::isSafeId(user)) {
    std::fprintf(stderr, "bisnavd: bad user '%s' or role '%s' (viewer|operator|admin)\n", user.c_str(), role_name.c_str());
    return 2;
  }
  auto store = http::AuthStore::open(cfg.users_file);
  if (!store) {
    std::fprintf(stderr, "bisnavd: %s\n", store.error().toString().c_str());
    return 1;
  }
  std::string password;
  std::getline(std::cin, password);
  auto hash = http::hashPassword(password);
  if (!hash) {
    std::fprintf(stderr, "bisnavd: %s\n", hash.error().toString().c_str());
    return 1;
  }
  if (auto st = store->putUser({user, *role, *hash}); !st) {
    std::fprintf(stderr, "bisnavd: %s\n", st.error().toString().c_str());
    return 1;
  }
  std::printf("password set for %s (%s) in %s\n", user.c_str(), role_name.c_str(), cfg.users_file.c_str());
  return 0;
}

}  // namespace bisnav
