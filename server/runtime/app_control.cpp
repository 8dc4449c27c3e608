// The control thread: fixed rate, SCHED_FIFO when permitted. Per tick: read the backend's inputs,
// decide the command (stale inputs / shutdown -> stop; executing -> MissionRunner; teleop with the
// dead-man), send it, publish one immutable TelemetryFrame (pointer swap) and notify the hub.
// No JSON, no file or network I/O, no lock held for longer than a copy.
#include "server/runtime/app_impl.hpp"

namespace bisnav::detail {

void AppImpl::controlLoop() {
  // Scheduling: run() sets SCHED_FIFO on this thread (or logs the fallback) right after creating it.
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
    if (runner && replan_failed_.exchange(false)) runner->replanFailed();
    const MissionState ms = mission_state_.load();
    const bool driving = ms == MissionState::kExecuting || ms == MissionState::kReplanning;  // replans keep driving
    backend_->sense();
    sim_clock_.set(backend_->time());  // the runner's and the SLAM worker's time base: the stamps' clock
    const std::shared_ptr<const LaserScan> new_scan = backend_->newScan();
    slam_->post(backend_->time(), backend_->odometry(), backend_->odometryPose().odom_from_vehicle, new_scan);
    const std::string& stale = backend_->staleReason();
    Command cmd = Command::stop(backend_->phiFront());
    std::string new_mode = "idle", new_reason;
    const double stop_at = stop_stamp_.load();
    if (stopping_.load()) {
      new_mode = "stop", new_reason = "shutdown";
      if (shutdown_since < 0) shutdown_since = now;
    } else if (!stale.empty()) {
      // Stale inputs stop the car whatever the state; a moving mission is stopped (the operator
      // restarts it when the inputs are back).
      new_mode = "stop", new_reason = stale;
      if (driving || ms == MissionState::kPaused) {
        std::lock_guard lk(wf_mu_);
        if (wf_.allows(ev::Stop{stale})) (void)applyLocked(ev::Stop{stale});
      }
    } else if (driving && runner) {
      runner->requestDistribution(hub_->avoidanceWanted());
      if (const auto rear = backend_->newRearScan()) runner->observeAuxScan(*rear);
      cmd = runner->tick(dt, backend_->odometry(), backend_->odometryPose(), new_scan.get());
      const TickTelemetry& tt = runner->lastTelemetry();
      new_mode = tt.stop != StopReason::kNone ? "stop" : std::string(controlModeName(tt.mode));
      new_reason = tt.stop != StopReason::kNone ? stopReasonName(tt.stop) : std::string(switchReasonName(tt.last_switch));
      if (runner->arrived()) {
        std::lock_guard lk(wf_mu_);
        if (wf_.state() == MissionState::kReplanning) {  // arrived on the old trajectory: the replan is obsolete
          (void)applyLocked(ev::ReplanReady{wf_.snapshot().path_id.value_or("")});
        }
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
    if (!backend_->act(cmd, dt)) send_failures_.fetch_add(1);  // the vehicle port (sim: one simulation step)
    if (new_mode != mode || new_reason != reason) mode = new_mode, reason = new_reason, mode_since = now;
    publish(seq, now, cmd, mode, mode_since, reason, ms, t_start,
            driving && runner && stale.empty() ? &runner->lastTelemetry() : nullptr);
    ticks_.fetch_add(1);
    if (shutdown_since >= 0 && (std::abs(backend_->speed()) < 0.01 || now - shutdown_since > 3.0)) break;
  }
  spdlog::info("control: vehicle stopped (v = {:.3f} m/s); control thread ends", backend_->speed());
  net::post(ioc_, [this] {
    if (listener_) listener_->stop();
    ioc_.stop();
  });
}

void AppImpl::publish(std::uint64_t seq, double now, const Command& cmd, const std::string& mode, double mode_since,
                      const std::string& reason, MissionState /*ms*/, std::chrono::steady_clock::time_point t_start,
                      const TickTelemetry* tt) {
  auto f = std::make_shared<http::TelemetryFrame>();
  const OdometryPose& op = backend_->odometryPose();
  const SlamEstimate est = slam_->estimate();
  const Pose2 mfo = est.map_from_odom;
  f->seq = seq;
  f->t = now;
  f->pose = mfo * op.odom_from_vehicle;
  f->v = backend_->speed();
  f->omega = 0.0;
  f->phi_front = backend_->phiFront();
  f->phi_rear = backend_->phiRear();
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
    const int n = std::clamp(tt->sector_count, 1, TickTelemetry::kMaxSectors);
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
      av->values.assign(tt->distribution.begin(), tt->distribution.begin() + std::clamp(tt->dist_v * tt->dist_phi, 0, TickTelemetry::kMaxGrid));
      av->desired = tt->desired;
      av->fused = tt->avoided;
      f->avoidance = std::move(av);
    }
  }
  {
    std::lock_guard lk(active_mu_);  // cached id: no file access on the control thread
    f->map_id = active_map_;
  }
  f->scan = backend_->latestScan();
  f->scan_is_new = backend_->newScan() != nullptr;
  if (f->scan_is_new) recent_scans_.add(backend_->newScan(), f->pose);  // for replans ("current obstacle map")
  if (!backend_->staleReason().empty()) f->errors.push_back({"staleInput", "FATAL", backend_->staleReason()});
  for (const auto& p : backend_->pedestrians()) {
    f->pedestrians.push_back({p.id, p.position.x(), p.position.y(), p.velocity.x(), p.velocity.y()});
  }
  f->period_ms = cfg_.control_period_s * 1000.0;
  f->missed_ticks = missed_.load();
  f->mission_revision = 0;
  const double tick = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  f->tick_ms = tick * 1000.0;
  tick_s_.add(tick);
  std::shared_ptr<const http::TelemetryFrame> old;
  {
    std::lock_guard lk(frame_mu_);  // pointer swap only; the old frame is released outside
    old = std::exchange(frame_, std::move(f));
  }
  hub_->notify();
}

}  // namespace bisnav::detail
