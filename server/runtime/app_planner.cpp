// The planner worker: operator plans (POST /missions, search again) and replans requested by the
// MissionRunner's ReplanMonitor while executing. One thread, below the control thread (nice
// planner.nice); it never holds a lock the control thread waits on for longer than a copy.
#include "server/runtime/app_impl.hpp"
#include "server/runtime/replan_planner.hpp"

namespace bisnav::detail {

void AppImpl::enqueuePlan(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done, bool again) {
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

// Control thread (the MissionRunner's PlannerCallback, called at most once per request): a copy
// into the job slot under a short priority-inheriting mutex, no allocation, never waits for planning.
void AppImpl::postReplan(const ReplanRequest& r) {
  replans_requested_.fetch_add(1, std::memory_order_relaxed);
  {
    std::lock_guard jk(job_mu_);
    replan_job_ = r;
  }
  job_cv_.notify_one();
}

PlannerOptions AppImpl::plannerOptions() const {
  PlannerOptions po;
  const auto& lim = scenario_.vehicle.limits;
  po.budget_s = cfg_.planner_budget_s;
  po.safety_margin_m = cfg_.planner_safety_margin_m;
  po.dt = cfg_.control_period_s;
  po.v_max = lim.v_max * 0.5, po.v_reverse_max = lim.v_reverse_max * 0.5, po.a_max = lim.a_max * 0.5;
  po.j_max = lim.j_max, po.a_lat_max = lim.a_lat_max * 0.5, po.phi_rate_max = lim.phi_rate_max * 0.8;
  return po;
}

Result<std::shared_ptr<const DistanceField>> AppImpl::fieldForActiveMap() {
  const auto active = maps_.active();
  if (!active) return makeError(ErrorCode::kConflict, "no active map");
  const std::uint64_t rev = maps_revision_.load();
  if (field_ && field_id_ == *active && field_rev_ == rev) return field_;
  auto m = maps_.get(*active);
  if (!m) return m.error();
  grid_ = std::make_shared<const OccupancyGrid>(std::move(m->obstacles));
  field_ = std::make_shared<const DistanceField>(buildDistanceField(*grid_));
  field_id_ = *active;
  field_rev_ = rev;
  return field_;
}

std::shared_ptr<http::PathSummary> AppImpl::summarise(const PlanResult& r, const Trajectory& traj, std::uint64_t seed) {
  auto path = std::make_shared<http::PathSummary>();
  path->path_id = "p-" + std::to_string(next_path_id_++);
  path->length = r.length_m;
  path->duration = traj.duration();
  path->cusps = r.cusps;
  path->planning_time = r.time_ms / 1000.0;
  path->seed = seed;
  for (const auto& s : traj.samples) path->points.push_back({s.state.x, s.state.y, s.state.theta, s.state.v});
  return path;
}

void AppImpl::plannerLoop() {
  if (auto st = setCurrentThreadNice(cfg_.planner_nice); !st) spdlog::warn("planner worker: {}", st.error().message);
  for (;;) {
    std::optional<PlanJob> job;
    std::optional<ReplanRequest> replan;
    {
      std::unique_lock lk(job_mu_);
      job_cv_.wait(lk, [this] { return job_.has_value() || replan_job_.has_value() || workers_stop_; });
      if (workers_stop_) return;
      if (job_) job = std::move(job_), job_.reset();  // the operator's request first
      else replan = replan_job_, replan_job_.reset();
    }
    if (replan) {
      runReplan(*replan);
      continue;
    }
    auto field = fieldForActiveMap();
    Result<http::MissionView> out = makeError(ErrorCode::kInternal, "planner did not run");
    if (!field) {
      std::lock_guard lk(wf_mu_);
      (void)wf_.apply(ev::PlanFailed{field.error().message}, uptime());
      mission_state_.store(wf_.state());
      out = field.error();
    } else {
      const Planner planner(model_, *field, plannerOptions());
      PlanRequest req;
      req.start = job->start;
      req.goal = job->goal;
      req.seed = job->seed;
      req.cancel = &plan_cancel_;
      const PlanResult r = planner.plan(req);
      std::lock_guard lk(wf_mu_);
      last_seed_ = job->seed;
      if (wf_.state() != MissionState::kPlanning) {
        out = makeError(ErrorCode::kCancelled, "planning was cancelled", "state=" + std::string(mission::stateName(wf_.state())));
      } else if (r.status != PlanStatus::kExact) {
        (void)wf_.apply(ev::PlanFailed{r.message}, uptime());
        mission_state_.store(wf_.state());
        out = planError(r);
      } else {
        auto traj = std::make_shared<Trajectory>(r.trajectory);
        auto path = summarise(r, *traj, job->seed);
        traj_ = traj;
        plan_field_ = *field;
        path_ = path;
        out = applyLocked(ev::PlanReady{path->path_id});
      }
    }
    job->done(std::move(out));
  }
}

// A replan: from the state in the request to the mission's goal, on the active map's obstacles plus
// what the laser saw in the last scans (replan_obstacles.hpp). The car keeps driving the old
// trajectory meanwhile (workflow state replanning); the new one is handed to the runner, which
// switches at its next tick from the measured state (tau = 0, flat law re-initialised, limiter),
// so the command stays continuous. A failed or obsolete replan leaves the old trajectory in force.
void AppImpl::runReplan(const ReplanRequest& request) {
  ReplanRequest r = request;
  // At most one switch-over per cooldown_s: the runner re-arms its monitor with every new
  // trajectory, so a persistent trigger would otherwise replan at tick rate. A request that comes
  // too early waits here (the car keeps driving) and then plans from the state at that moment.
  const double wait_s = last_switch_t_ + cfg_.replan.cooldown_s - uptime();
  if (wait_s > 0.0) {
    std::unique_lock lk(job_mu_);
    job_cv_.wait_for(lk, std::chrono::duration<double>(wait_s), [this] { return workers_stop_ || job_.has_value(); });
    if (workers_stop_) return;
    lk.unlock();
    if (const auto f = telemetry()) r.from = VehicleState{f->pose.x, f->pose.y, f->pose.theta, f->phi_front, 0.0};
  }
  http::ReplanInfo info;
  info.sequence = r.sequence;
  info.reason = std::string(replanReasonName(r.reason));
  info.t = uptime();
  info.status = "planning";
  std::shared_ptr<MissionRunner> runner;
  {
    std::lock_guard rk(runner_mu_);
    runner = runner_active_;
  }
  {
    std::lock_guard lk(wf_mu_);
    if (!runner || wf_.state() != MissionState::kExecuting) {  // paused / stopped / arrived meanwhile
      info.status = "dropped";
      info.message = "mission is " + std::string(mission::stateName(wf_.state()));
      last_replan_ = info;
      replans_dropped_.fetch_add(1);
      replan_failed_.store(true);
    } else {
      replans_ = r.sequence;
      last_replan_ = info;
      plan_cancel_.store(false);
      (void)applyLocked(ev::Replan{info.reason});
    }
  }
  broadcastReplan(info);
  if (info.status == "dropped") return;
  {
    // What the car was doing when it asked: the operator's "why did it replan" in the log.
    const TickTelemetry tt = runner->latestTelemetry();
    std::string sectors;
    for (int i = 0; i < tt.sector_count; ++i) sectors += fmt::format("{}{:.2f}/{:.2f}", i ? " " : "", tt.sectors_raw[static_cast<std::size_t>(i)], tt.sectors[static_cast<std::size_t>(i)]);
    spdlog::info("replan {} ({}) from ({:.2f}, {:.2f}, {:.2f}) v {:.2f}; mode {}, desired ({:.2f}, {:.2f}) avoided ({:.2f}, {:.2f}); sectors raw/eff [{}]",
                 r.sequence, info.reason, r.from.x, r.from.y, r.from.theta, r.from.v, controlModeName(tt.mode), tt.desired.v,
                 tt.desired.phi, tt.avoided.v, tt.avoided.phi, sectors);
  }
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult pr;
  std::string fail;
  if (auto field = fieldForActiveMap(); !field) {
    fail = field.error().message;
  } else {
    // The shared replan policy (replan_planner.hpp): people kept at the avoidance's passing margin,
    // then half of it, then 0; no safety margin for an invalid start; long reverse driving only
    // forward-only or when nobody is remembered around the car.
    PlanRequest req;
    req.start = r.from;
    req.goal = r.goal;
    req.seed = last_seed_ + 7919u * r.sequence;
    req.cancel = &plan_cancel_;
    const ReplanPolicy policy = replanPolicyFor(runner.get(), r, cfg_.replan_people_margin_m, cfg_.replan_max_reverse_m,
                                                cfg_.replan_forward_search_iterations);
    const TickTelemetry now_tel = runner->latestTelemetry();
    const ReplanOutcome out = planReplan(model_, *grid_, **field, recent_scans_.snapshot(), req, plannerOptions(), policy,
                                         now_tel.remembered_tracks);
    for (std::size_t k = 0; k + 1 < out.attempts.size(); ++k) {
      const ReplanAttempt& a = out.attempts[k];
      spdlog::info("replan {}: {} with people kept at {:.2f} m, safety margin {:.2f} m{}: {}", r.sequence,
                   planStatusName(a.status), a.people_margin_m, a.safety_margin_m, a.forward_only ? ", forward only" : "",
                   a.message);
    }
    pr = out.result;
    info.people_margin = out.people_margin_m;
    if (pr.status != PlanStatus::kExact) fail = std::string(planStatusName(pr.status)) + ": " + pr.message;
  }
  info.planning_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  replan_time_s_.add(info.planning_time);
  {
    std::lock_guard lk(wf_mu_);
    if (wf_.state() != MissionState::kReplanning) {
      info.status = "dropped";
      info.message = "mission became " + std::string(mission::stateName(wf_.state())) + " while replanning";
      replans_dropped_.fetch_add(1);
      replan_failed_.store(true);  // after a resume the monitor may ask again
    } else if (!fail.empty()) {
      info.status = "failed";
      info.message = fail;
      replans_failed_.fetch_add(1);
      replan_failed_.store(true);  // the control thread lets the monitor ask again after its cooldown
      (void)applyLocked(ev::ReplanReady{wf_.snapshot().path_id.value_or("")});  // back to executing the old path
    } else {
      auto traj = std::make_shared<Trajectory>(pr.trajectory);
      auto path = summarise(pr, *traj, last_seed_ + 7919u * r.sequence);
      traj_ = traj;
      path_ = path;
      runner->offerTrajectory(traj);
      info.status = "switched";
      info.path_id = path->path_id;
      replans_switched_.fetch_add(1);
      last_switch_t_ = uptime();
      (void)applyLocked(ev::ReplanReady{path->path_id});
    }
    last_replan_ = info;
  }
  spdlog::info("replan {}: {} in {:.0f} ms{}{}{}", r.sequence, info.status, info.planning_time * 1000.0,
               info.message.empty() ? "" : ": ", info.message,
               pr.status == PlanStatus::kExact ? fmt::format(" (length {:.1f} m, {} cusps, starts {})", pr.length_m, pr.cusps,
                                                             !pr.trajectory.samples.empty() && pr.trajectory.samples.front().direction < 0 ? "in reverse" : "forward")
                                              : std::string());
  broadcastReplan(info);
}

void AppImpl::broadcastReplan(const http::ReplanInfo& info) {
  hub_->broadcastEvent(std::make_shared<const std::string>(Json{{"type", "replan"}, {"replan", http::replanJson(info)}}.dump()));
}

}  // namespace bisnav::detail
