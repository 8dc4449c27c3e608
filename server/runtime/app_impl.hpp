#pragma once
// bisnavd's composition root, internal declaration (see app.hpp for the threads and their contract).
// The implementation is split by role:
//   app.cpp          construction, run(), shutdown, App::create, --set-password
//   app_control.cpp  the control thread (controlLoop, publish): fixed rate, no JSON, no network
//   app_planner.cpp  the planner worker (plans, replans) and the distance field it plans on
//   app_backend.cpp  the http::ApiBackend the REST/WS layers call (maps, workflow, metrics)
// Not a public header: only the app*.cpp files include it.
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
#include <filesystem>
#include <map>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>
#include <utility>

#include "drivers/sim/simulation.hpp"
#include "navigation/core/angle.hpp"
#include "navigation/mapping/distance_field.hpp"
#include "navigation/mapping/obstacle_map.hpp"
#include "navigation/planning/planner.hpp"
#include "server/http/api_routes.hpp"
#include "server/http/listener.hpp"
#include "server/http/map_grid_json.hpp"
#include "server/http/status_json.hpp"
#include "server/runtime/control_backend.hpp"
#include "server/runtime/map_store.hpp"
#include "server/runtime/mission_runner.hpp"
#include "server/runtime/replan_obstacles.hpp"
#include "server/runtime/scenario_config.hpp"
#include "server/runtime/slam_worker.hpp"
#include "server/runtime/thread_priority.hpp"
#include "server/ws/telemetry_hub.hpp"
#include "server/ws/websocket_session.hpp"

namespace bisnav::detail {

namespace net = boost::asio;
using http::Json;
using mission::MissionState;
namespace ev = mission::ev;

// Fixed-size ring of samples for quantiles (no allocation on the control thread).
class SampleRing {  // the mutex is priority-inheriting: the control thread adds, the io thread reads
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
  mutable PiMutex mu_;
  std::array<double, 4096> buf_{};
  std::size_t n_ = 0;
};

struct PlanJob {
  Pose2 goal;
  VehicleState start;
  std::uint64_t seed = 1;
  http::ApiBackend::MissionDone done;
};

inline Error planError(const PlanResult& r) {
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

inline bool teleopState(MissionState s) {
  return s == MissionState::kIdle || s == MissionState::kMapping || s == MissionState::kMapReady ||
         s == MissionState::kArrived || s == MissionState::kStopped || s == MissionState::kGoalSet ||
         s == MissionState::kPathProposed || s == MissionState::kValidated;
}

class AppImpl final : public App, public http::ApiBackend {
 public:
  AppImpl(ServerConfig cfg, ScenarioConfig sc, std::shared_ptr<const VehicleModel> model,
          std::unique_ptr<ManualClock> clock, std::unique_ptr<ControlBackend> backend, http::AuthStore auth);

  ~AppImpl() override;

  // ------------------------------------------------------------------ App
  int run() override;

  void requestStop() override { stopping_.store(true); }

  // ------------------------------------------------------------------ ApiBackend: reads
  std::string backendName() const override { return cfg_.backend; }
  double uptime() const override;
  std::shared_ptr<const http::TelemetryFrame> telemetry() const override;
  http::MissionView mission() const override;
  Json factsheet() const override;

  // ------------------------------------------------------------------ maps
  static Json mapJson(const MapMetadata& m, const std::optional<std::string>& active);
  Result<Json> listMaps() override;
  Result<Json> mapInfo(const std::string& id) override;
  Result<Json> mapGrid(const std::string& id) override;
  Result<std::string> mapArchive(const std::string& id) override;
  Result<Json> uploadMap(const std::string& id, const std::string& bytes) override;
  Result<http::MissionView> activateMap(const std::string& id) override;
  Status deleteMap(const std::string& id) override;

  // ------------------------------------------------------------------ workflow
  Result<http::MissionView> startMapping() override;
  Result<http::MissionView> stopMapping(const std::string& map_id, bool save, Json* map_out) override;
  void planMission(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done) override;
  void searchAgain(std::optional<std::uint64_t> seed, MissionDone done) override;
  Result<http::MissionView> accept() override { return simple(ev::Accept{}); }
  Result<http::MissionView> start() override;
  Result<http::MissionView> pause() override { return simple(ev::Pause{}); }
  Result<http::MissionView> resume() override { return simple(ev::Resume{}); }
  Result<http::MissionView> cancel() override;
  Status stop(const std::string& reason) override;
  Status initPosition(const Pose2& pose, const std::optional<std::string>& map_id) override;
  Status teleop(double v, double phi) override;

  std::string metricsText() const override;

 private:
  bool MissionWorkflow_isMoving() const { return mission::MissionWorkflow::isMoving(mission_state_.load()) && mission_state_.load() != MissionState::kMapping; }

  http::MissionView viewLocked() const;
  Error conflictLocked(const mission::MissionEvent& e) const;
  Result<http::MissionView> applyLocked(const mission::MissionEvent& e);
  Result<http::MissionView> simple(const mission::MissionEvent& e);

  // ------------------------------------------------------------------ planner worker
  void enqueuePlan(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done, bool again = false);

  Result<std::shared_ptr<const DistanceField>> fieldForActiveMap();
  PlannerOptions plannerOptions() const;
  MissionRunnerOptions runnerOptions(const Pose2& goal) const;
  double steerLagS() const;  // control.actuator_lag.steer_s, or the simulated servo's steer_tau
  double speedLagS() const;  // control.actuator_lag.speed_s, or the simulated servo's speed_tau
  std::shared_ptr<http::PathSummary> summarise(const PlanResult& r, const Trajectory& traj, std::uint64_t seed);
  // Replanning: postReplan is the MissionRunner's PlannerCallback (control thread, never blocks);
  // runReplan runs on the planner worker; broadcastReplan sends the WS "replan" event.
  void postReplan(const ReplanRequest& r);
  void runReplan(const ReplanRequest& r);
  void broadcastReplan(const http::ReplanInfo& info);
  // A map was saved, uploaded, deleted or activated: the grid and distance-field caches are stale.
  void mapsChanged();

  void plannerLoop();

  // ------------------------------------------------------------------ control thread
  void controlLoop();

  void publish(std::uint64_t seq, double now, const Command& cmd, const std::string& mode, double mode_since,
               const std::string& reason, MissionState /*ms*/, std::chrono::steady_clock::time_point t_start,
               const TickTelemetry* tt);

  void refreshActiveMap();

  void shutdownWorkers();

  ServerConfig cfg_;
  ScenarioConfig scenario_;
  std::shared_ptr<const VehicleModel> model_;
  std::unique_ptr<ManualClock> clock_;  // = backend_->time(), set by the control thread each tick (stamps' time base)
  ManualClock& sim_clock_;
  std::unique_ptr<ControlBackend> backend_;  // vehicle + laser ports; control thread only
  MapStore maps_;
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

  mutable PiMutex frame_mu_;
  std::shared_ptr<const http::TelemetryFrame> frame_;
  PiMutex teleop_mu_;
  Command teleop_;
  double teleop_stamp_ = -1e9;
  std::atomic<double> stop_stamp_{-1e9};
  mutable PiMutex active_mu_;
  std::string active_map_;  // maps_.active(), refreshed on activate/delete/save (guarded by active_mu_)
  std::atomic<bool> realtime_{false};

  mutable std::mutex wf_mu_;
  mission::MissionWorkflow wf_;
  std::atomic<MissionState> mission_state_{MissionState::kIdle};
  std::shared_ptr<const http::PathSummary> path_;
  std::shared_ptr<const Trajectory> traj_;
  std::shared_ptr<const DistanceField> plan_field_;  // the static map traj_ was first planned on (runner's static relief)
  std::uint64_t next_path_id_ = 1;
  std::uint64_t last_seed_ = 1;

  PiMutex runner_mu_;
  std::shared_ptr<MissionRunner> runner_pending_;
  std::shared_ptr<MissionRunner> runner_active_;  // the executing runner (replans hand it their trajectory)
  bool runner_clear_ = false;

  std::unique_ptr<SlamWorker> slam_;  // localisation + mapping (its own thread)

  PiMutex job_mu_;  // the control thread posts replans under it
  std::condition_variable_any job_cv_;
  std::optional<PlanJob> job_;
  std::optional<ReplanRequest> replan_job_;       // guarded by job_mu_
  std::atomic<bool> replan_failed_{false};        // planner -> control thread: runner->replanFailed()
  RecentScans recent_scans_;                      // control thread writes, planner reads
  std::uint64_t replans_ = 0;                     // guarded by wf_mu_: requests of the current mission
  std::optional<http::ReplanInfo> last_replan_;   // guarded by wf_mu_
  std::atomic<std::uint64_t> replans_requested_{0}, replans_switched_{0}, replans_failed_{0}, replans_dropped_{0};
  SampleRing replan_time_s_;
  double last_switch_t_ = -1e9;                   // planner thread only: uptime of the last switch-over
  std::atomic<std::uint64_t> maps_revision_{0};   // +1 per map save/upload/delete/activate
  std::atomic<bool> plan_cancel_{false};
  bool workers_stop_ = false;
  std::shared_ptr<const DistanceField> field_;  // planner thread only
  std::shared_ptr<const OccupancyGrid> grid_;   // planner thread only: the stored grid of field_
  std::string field_id_;
  std::uint64_t field_rev_ = ~0ull;

  // GET /maps/{id}/grid cache: the JSON of a map (id + checksum), dropped by mapsChanged() and
  // re-validated against the file's size + mtime (a file replaced behind bisnavd's back).
  struct GridCacheEntry {
    std::string checksum;
    std::uintmax_t size = 0;
    std::filesystem::file_time_type mtime;
    std::uint64_t revision = 0;
    std::shared_ptr<const Json> json;
  };
  mutable std::mutex grid_mu_;
  std::map<std::string, GridCacheEntry> grid_cache_;
  std::atomic<std::uint64_t> grid_hits_{0}, grid_misses_{0};


  SampleRing tick_s_, jitter_s_, stop_latency_s_;
  std::atomic<std::uint64_t> ticks_{0}, missed_{0}, send_failures_{0};
};

}  // namespace bisnav::detail
