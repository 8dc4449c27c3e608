#include "server/runtime/mission_runner.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <utility>

#include "navigation/control/trajectory_reference.hpp"
#include "navigation/core/angle.hpp"

namespace bisnav {
namespace {

double steadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU time of the calling thread (s): separates the tick's own cost from preemption on a loaded machine.
double threadCpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The avoidance grid spans the vehicle's command range with the verified resolution (tech-notes §3:
// 0.0125 m/s, 0.005 rad).
// The creep's swept check needs the returns within its reach only (footprint + stopping distance).
constexpr int kNearCapacity = 4096;  // scan returns + the static map's obstacle edges near the car
constexpr float kNearRange = 3.0f;  // m from the laser

AvoidanceOptions avoidanceFor(AvoidanceOptions o, const CommandLimitTable& t, const SectorOptions& s) {
  o.sectors = s.sectors;
  o.fov_min = s.fov_min;
  o.fov_max = s.fov_max;
  o.v_min = -t.v_reverse_max;
  o.v_max = t.v_max;
  o.phi_max = t.phi_max;
  o.grid_v = static_cast<int>(std::lround((o.v_max - o.v_min) / 0.0125)) + 1;
  o.grid_phi = static_cast<int>(std::lround(2.0 * o.phi_max / 0.005)) + 1;
  // The grid argmax quantises the law's command to 0.0125 m/s / 0.005 rad even in free space (a
  // 0.0025 rad steering dither on the flat law); polish to the continuous mode.
  o.polish = true;
  return o;
}

}  // namespace

const char* stopReasonName(StopReason r) {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kNoTrajectory: return "no_trajectory";
    case StopReason::kStaleOdometry: return "stale_odometry";
    case StopReason::kStaleScan: return "stale_scan";
    case StopReason::kArrived: return "arrived";
    case StopReason::kInvalidState: return "invalid_state";
    case StopReason::kOperator: return "operator";
  }
  return "?";
}

std::vector<Vec2> footprintOutline(const std::vector<Vec2>& polygon, double spacing_m) {
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Vec2 a = polygon[i], b = polygon[(i + 1) % polygon.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / std::max(spacing_m, 0.01))));
    for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  return out;
}

double sweptStaticClearance(const VehicleModel& model, const VehicleState& from, double phi, int direction,
                            const std::vector<Vec2>& outline, const DistanceField& field, double hit_m, double range_m) {
  VehicleState q = from;
  const double phi_max = model.params().limits.phi_max;
  q.phi = std::clamp(phi, -phi_max, phi_max);
  // Speed of the fastest outline point per unit of F's speed (rotation about the ICR; 1 when straight).
  double reach = 1.0;
  if (std::fabs(q.phi) > 1e-6) {
    const Vec2 icr = model.icr(q.phi);
    const double rf = (Vec2(model.wheelbase(), 0.0) - icr).norm();
    if (rf > 1e-9)
      for (const Vec2& b : outline) reach = std::max(reach, (b - icr).norm() / rf);
  }
  // An outline point within hit_m of the map at the start (the estimate a few cm into a parked car's
  // mapped cells, the car nose-in at it) may move as long as it does not get closer than it was: a car
  // that backs out of such a pose is not stopped by the cells its own nose is in (uni_examples seed 16,
  // session 16). The first kMaxTouching points are followed so (fixed storage: no allocation).
  constexpr std::size_t kMaxTouching = 256;
  constexpr double kDeeper = 0.01;  // m, the field's noise along a tangential move
  std::array<double, kMaxTouching> start_d;
  bool touching = false;
  double s = 0.0;
  for (int it = 0; it < 400 && s <= range_m; ++it) {
    const double c = std::cos(q.theta), sn = std::sin(q.theta);
    double d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < outline.size(); ++k) {
      const Vec2& b = outline[k];
      const double dk = field.at(Vec2(q.x + c * b.x() - sn * b.y(), q.y + sn * b.x() + c * b.y()));
      if (k < kMaxTouching) {
        if (it == 0) start_d[k] = dk;
        if (start_d[k] < hit_m) {
          touching = true;
          if (dk < start_d[k] - kDeeper) return s;  // deeper than it started
          continue;                                 // touching, not deeper: not the step's limit
        }
      }
      d = std::min(d, dk);
    }
    if (d < hit_m) return s;
    if (!std::isfinite(d)) d = hit_m;  // every point touching: the smallest step
    // No outline point moves more than reach x F's travel: a step of the free distance / reach cannot
    // pass through an obstacle (sphere tracing).
    double ds = std::max((d - 0.5 * hit_m) / reach, 0.02);
    if (touching) ds = std::min(ds, std::max(hit_m / reach, 0.02));  // a touching point checked every few cm
    q = model.step(q, direction >= 0 ? 1.0 : -1.0, 0.0, ds);
    s += ds;
  }
  return std::numeric_limits<double>::infinity();
}

MissionRunner::MissionRunner(std::shared_ptr<const VehicleModel> model, std::unique_ptr<Localiser> localiser,
                             const MissionRunnerOptions& options, const Clock& clock, PlannerCallback planner)
    : model_(std::move(model)),
      localiser_(std::move(localiser)),
      opt_(options),
      clock_(clock),
      planner_(std::move(planner)),
      box_(FootprintBox::of(model_->params().footprint)),
      law_(model_, options.flat_law),
      ttb_([&] {
        TtbOptions t = options.ttb;
        t.phi_max = options.limits.phi_max;
        return t;
      }()),
      selector_(options.selector),
      avoidance_(avoidanceFor(options.avoidance, options.limits, options.sectors)),
      tracker_(options.tracker),
      aux_tracker_([&] {
        TrackerOptions o = options.tracker;
        o.first_id = 1u << 30;  // the front tracker's ids stay below
        return o;
      }()),
      blind_(blindZoneFittedTo(options.blind_zone, options.limits.a_max, options.speed_servo.tau_s), box_.x_min,
             box_.half_width),
      governor_([&] {
        PedestrianGovernorOptions g = governorFittedTo(options.governor, options.limits.a_max, options.speed_servo.tau_s);
        g.side_max_age_s = options.blind_zone.memory_s;  // the sides count every sighting the memory keeps
        return g;
      }(), box_.x_max, blind_.rearX(), blind_.halfWidth()),
      seen_free_(options.seen_free),
      creep_(options.creep, blind_.rearX(), box_.x_max, blind_.halfWidth()),
      monitor_(options.replan),
      crowd_(options.crowd_detour),
      limiter_(options.limits, options.speed_servo),
      grid_(avoidance_.makeDisplayGrid()) {
  if (grid_.values.size() > static_cast<std::size_t>(TickTelemetry::kMaxGrid)) {
    AvoidanceOptions o = avoidance_.options();
    o.display_v = 26;
    o.display_phi = 17;
    grid_ = BayesianAvoidance(o).makeDisplayGrid();
  }
  sectors_.count = std::clamp(opt_.sectors.sectors, 1, SectorDistances::kMaxSectors);
  std::fill(sectors_.d.begin(), sectors_.d.end(), opt_.sectors.max_distance);
  sectors_raw_ = sectors_;
  sectors_relieved_ = sectors_;
  unmapped_scan_.ranges.reserve(4096);  // the scan copy for the tracker (static relief): no allocation per tick
  unmapped_scan_.intensities.reserve(4096);
  for (LaserScan* s : {&aux_scan_, &unmapped_aux_}) {
    s->ranges.reserve(4096);
    s->intensities.reserve(4096);
  }
  near_map_.resize(static_cast<std::size_t>(kNearCapacity));  // the creep's scan points: fixed capacity
  near_vehicle_.resize(static_cast<std::size_t>(kNearCapacity));
  outline_ = footprintOutline(model_->params().footprint, 0.2);
  want_distribution_.store(opt_.publish_distribution);
}

void MissionRunner::offerTrajectory(std::shared_ptr<const Trajectory> trajectory) {
  std::lock_guard<std::mutex> lock(slot_mutex_);
  offered_ = std::move(trajectory);
}

TickTelemetry MissionRunner::latestTelemetry() const {
  std::lock_guard<std::mutex> lock(tel_mutex_);
  return published_;
}

void MissionRunner::setStaticMap(std::shared_ptr<const DistanceField> field) {
  static_map_ = std::move(field);
  static_edge_.clear();
  if (!static_map_) return;
  // An edge cell: an obstacle cell with a free 4-neighbour (the interior cannot be reached first).
  const DistanceField& f = *static_map_;
  const GridGeometry& g = f.geometry;
  static_edge_.assign(f.dist.size(), 0);
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      if (f.dist[g.index(c, r)] > 0.0f) continue;
      const bool edge = (c > 0 && f.dist[g.index(c - 1, r)] > 0.0f) || (c + 1 < g.width && f.dist[g.index(c + 1, r)] > 0.0f) ||
                        (r > 0 && f.dist[g.index(c, r - 1)] > 0.0f) || (r + 1 < g.height && f.dist[g.index(c, r + 1)] > 0.0f);
      static_edge_[g.index(c, r)] = edge ? 1 : 0;
    }
}

int MissionRunner::appendStaticEdges(const Pose2& pose, int count) {
  if (!static_map_) return count;
  const GridGeometry& g = static_map_->geometry;
  const double reach = 3.5;  // m around R: the footprint (< 2 m from R) swept over the creep's <= 0.6 m
  const int c0 = std::max(0, g.col(pose.x - reach)), c1 = std::min(g.width - 1, g.col(pose.x + reach));
  const int r0 = std::max(0, g.row(pose.y - reach)), r1 = std::min(g.height - 1, g.row(pose.y + reach));
  const Pose2 vehicle_from_map = pose.inverse();
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) {
      if (count >= kNearCapacity) return count;
      if (static_edge_[g.index(c, r)] != 0) near_vehicle_[static_cast<std::size_t>(count++)] = vehicle_from_map * g.cellCentre(c, r);
    }
  return count;
}

GovernorTurn MissionRunner::turnOf(double phi) const {
  if (std::fabs(phi) < 1e-4) return {};
  const Vec2 c = model_->icr(phi);
  const double r_front = std::hypot(model_->wheelbase() - c.x(), c.y());
  if (!(r_front > 1e-6) || !std::isfinite(r_front)) return {};
  return {(c.y() > 0.0 ? 1.0 : -1.0) / r_front, c.x()};
}

Command MissionRunner::stopCommand(StopReason r, double dt) {
  tel_.stop = r;
  const LimitedCommand lc = limiter_.apply(Command::stop(limiter_.last().phi), dt, tel_.v);
  tel_.desired = Command::stop(limiter_.last().phi);
  tel_.avoided = tel_.desired;
  tel_.applied = lc.command;
  tel_.limiter_flags = lc.flags;
  return lc.command;
}

void MissionRunner::trackAndRemember(const LaserScan& scan, const LaserScan& returns, MovingObstacleTracker& tracker,
                                     const Pose2& pose, double now) {
  tracker.update(returns, pose);
  blind_.observe(tracker, now);
  blind_.forgetSeenFree(scan, pose, scan.vehicle_from_laser, now);
  seen_free_.observe(scan, pose, scan.vehicle_from_laser);
}

void MissionRunner::observeAuxScan(const LaserScan& scan) {
  aux_scan_ = scan;
  aux_pending_ = true;
}

Command MissionRunner::tick(double dt, const OdometrySample& odo, const OdometryPose& odo_pose, const LaserScan* scan) {
  const double t0 = steadyNow();
  const double c0 = threadCpuNow();
  const double now = clock_.now();
  tel_.tick = ++tick_count_;
  tel_.t = now;
  tel_.stop = StopReason::kNone;
  tel_.replan = ReplanReason::kNone;
  tel_.has_distribution = false;
  tel_.governor_cap = 1e9;
  tel_.stop_band = false;

  // 1. Hand-over of a new plan (a pointer swap; the old trajectory is released here).
  bool new_plan = false;
  {
    std::lock_guard<std::mutex> lock(slot_mutex_);
    if (offered_) {
      trajectory_ = std::move(offered_);
      offered_.reset();
      new_plan = true;
    }
  }
  // 2. Localisation and the measured state.
  const Pose2 pose = localiser_->update(odo, odo_pose, scan);
  VehicleState est;
  est.x = pose.x;
  est.y = pose.y;
  est.theta = pose.theta;
  est.phi = odo.phi;
  // v_R = v_F cos(phi) / cos(f(phi))  (tech-notes §2.2)  ->  v_F = v_R cos f / cos phi.
  est.v = odo.vRear() * std::cos(model_->rearSteer(odo.phi)) / std::cos(odo.phi);
  tel_.pose = pose;
  tel_.phi = est.phi;
  tel_.v = est.v;
  if (first_tick_) {
    limiter_.reset(est.v, est.phi);
    first_tick_ = false;
    last_scan_t_ = now;  // the scan clock starts with the mission
  }
  // 3. Perception.
  if (scan) {
    last_scan_t_ = scan->stamp;
    computeSectorDistances(*scan, opt_.sectors, sectors_raw_);
    if (static_map_) {
      relief_stats_ = computeRelievedSectorDistances(*scan, opt_.sectors, pose, *static_map_, opt_.static_relief, sectors_relieved_);
      removeMappedReturns(*scan, pose, *static_map_, opt_.static_relief, unmapped_scan_);
      unmapped_near_m_ = 1e9;  // the nearest return the static map does not explain
      for (std::size_t i = 0; i < unmapped_scan_.size(); ++i)
        if (unmapped_scan_.valid(i)) unmapped_near_m_ = std::min(unmapped_near_m_, static_cast<double>(unmapped_scan_.ranges[i]));
      // A blinded sector (sectors.hpp: something against the laser window) stays blocked when relieved,
      // and what is in it is unknown, not explained by the map.
      for (int k = 0; k < sectors_raw_.count; ++k) {
        if (sectors_raw_.d[static_cast<std::size_t>(k)] > 0.0) continue;
        sectors_relieved_.d[static_cast<std::size_t>(k)] = 0.0;
        unmapped_near_m_ = 0.0;
      }
    } else {
      sectors_relieved_ = sectors_raw_;
    }
    trackAndRemember(*scan, static_map_ ? unmapped_scan_ : *scan, tracker_, pose, now);
    vehicle_from_laser_ = scan->vehicle_from_laser;
    // The returns near the car (every return: people, parked cars) for the creep's swept check, kept in
    // the map frame so that later ticks see them where they were.
    near_count_ = 0;
    for (std::size_t i = 0; i < scan->size() && near_count_ < kNearCapacity; ++i)
      if (scan->valid(i) && scan->ranges[i] < kNearRange) near_map_[static_cast<std::size_t>(near_count_++)] = pose * scan->pointInVehicle(i);
  }
  // A second laser (observeAuxScan): tracking and the memories only, not the sectors.
  if (aux_pending_) {
    aux_pending_ = false;
    if (static_map_) removeMappedReturns(aux_scan_, pose, *static_map_, opt_.static_relief, unmapped_aux_);
    trackAndRemember(aux_scan_, static_map_ ? unmapped_aux_ : aux_scan_, aux_tracker_, pose, now);
  }
  // The avoidance input is chosen after the selector (step 6): relieved sectors only while the car is on
  // its plan (flat mode), the raw ones once it has left it (TTB / frozen: dodging, or off the path the
  // planner cleared); then the moving-obstacle prediction.
  auto effectiveSectors = [&](ControlMode mode) {
    sectors_ = mode == ControlMode::kFlat ? sectors_relieved_ : sectors_raw_;
    prediction_ = tracker_.shortenSectors(sectors_, opt_.sectors, pose, vehicle_from_laser_);
    tel_.sector_count = sectors_.count;
    std::copy(sectors_.d.begin(), sectors_.d.end(), tel_.sectors.begin());
    tel_.moving_tracks = prediction_.moving_tracks;
    tel_.min_ttc_s = prediction_.min_ttc_s;
    tel_.remembered_tracks = blind_.remembered();
  };
  effectiveSectors(ControlMode::kTtb);  // raw until the selector has run (stop paths)
  std::copy(sectors_raw_.d.begin(), sectors_raw_.d.end(), tel_.sectors_raw.begin());
  tel_.scan_returns = relief_stats_.returns;
  tel_.mapped_returns = relief_stats_.mapped;

  Command out;
  auto finish = [&](Command c) {
    tel_.replans = replans_;
    tel_.arrived = arrived_;
    tel_.trajectory_id = trajectory_ ? trajectory_->id : 0;
    tel_.tick_us = (steadyNow() - t0) * 1e6;
    tel_.tick_cpu_us = (threadCpuNow() - c0) * 1e6;
    {
      std::lock_guard<std::mutex> lock(tel_mutex_);
      published_ = tel_;
    }
    return c;
  };
  // 4. Freshness and preconditions.
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta) || !std::isfinite(est.v))
    return finish(stopCommand(StopReason::kInvalidState, dt));
  if (now - odo.stamp > opt_.odometry_max_age_s) return finish(stopCommand(StopReason::kStaleOdometry, dt));
  if (now - last_scan_t_ > opt_.scan_max_age_s) return finish(stopCommand(StopReason::kStaleScan, dt));
  if (!trajectory_ || trajectory_->empty()) return finish(stopCommand(StopReason::kNoTrajectory, dt));
  if (new_plan) {
    // Hand-over (issue 6 Deliver 5, "switch over without a jerk"): a replan asked while driving starts its
    // profile at the speed of the request (speed_profile.hpp v_start) from the pose of the request, which
    // the car has left by the time the plan arrives; it takes over at the sample nearest to the car's flat
    // point within the time since the request (+ kHandOverSlackS), so position and speed both continue.
    // A plan from rest starts at 0 as before.
    double tau0 = 0.0;
    if (std::fabs(trajectory_->samples.front().state.v) > 0.0 && request_t_ >= 0.0) {
      const int i = nearestSample(*trajectory_, model_->flatPoint(est), 0.0, std::max(0.0, now - request_t_) + kHandOverSlackS);
      if (i > 0) tau0 = trajectory_->samples[static_cast<std::size_t>(i)].t;
    }
    selector_.start(tau0);
    monitor_.reset();
    // A crowd detour taken: its crowd is remembered for the later replans. Any plan that is not an
    // answer to a request (a new mission) forgets it.
    if (replan_pending_ && pending_reason_ == ReplanReason::kCrowdAhead) {
      detour_crowd_ = pending_crowd_;
      detour_t_ = now;
    } else if (!replan_pending_) {
      detour_crowd_.n = 0;
    }
    replan_pending_ = false;
  }
  // 5. Arrival: R within the tolerances of the goal at the end of the plan.
  const double to_goal = std::hypot(pose.x - opt_.goal.x, pose.y - opt_.goal.y);
  if (arrived_ || (to_goal < opt_.goal_position_tol_m &&
                   std::fabs(angleDiff(pose.theta, opt_.goal.theta)) < opt_.goal_heading_tol_rad &&
                   selector_.tau() >= trajectory_->duration() - 1e-9)) {
    arrived_ = true;
    return finish(stopCommand(StopReason::kArrived, dt));
  }
  // 6. Selector and law.
  const SelectorOutput sel = selector_.update(*model_, *trajectory_, est, dt);
  effectiveSectors(sel.mode);
  if (sel.reinit_flat) law_.reset(est);
  Command desired;
  if (sel.mode == ControlMode::kFlat) {
    desired = law_.update(est, FlatReference::fromSample(sel.reference), dt).command;
  } else {
    desired = ttb_.compute(*model_, est, sel.reference).command;
  }
  // 7. Avoidance (sequential fusion: the law's command is the desired command).
  Command avoided = desired;
  tel_.out_of_view_near =
      blind_.rememberedOutOfViewWithin(pose, seen_free_.options().people_radius, now, seen_free_.options().out_of_view_s);
  tel_.creep = false;
  tel_.creep_free_m = -1.0;
  if (opt_.use_avoidance) {
    const AvoidanceResult r = avoidance_.fuse(desired.v, desired.phi, sectors_.view());
    avoided = {r.v, r.phi};
    tel_.fused_v = r.v;
    // Reversing: nothing behind is in the laser's field; cap by the remembered tracks.
    tel_.rear_clear_m = blind_.rearClearance(pose, now);
    avoided.v = blind_.limitReverse(avoided.v, tel_.rear_clear_m);
    if (static_map_ && avoided.v < 0.0) {
      const double hit = blind_.options().static_hit_m, range = blind_.options().static_range_m;
      // Along the arcs of the measured and of the commanded steering (one sweep when they agree).
      const double swept = sweptStaticClearance(*model_, est, est.phi, -1, outline_, *static_map_, hit, range);
      const double rs = std::min({blind_.rearStaticClearance(pose, *static_map_), swept,
                                  std::fabs(avoided.phi - est.phi) < 1e-9
                                      ? swept
                                      : sweptStaticClearance(*model_, est, avoided.phi, -1, outline_, *static_map_, hit, range)});
      avoided.v = blind_.limitReverse(avoided.v, rs, blind_.options().static_stop_distance);
      tel_.rear_clear_m = std::min(tel_.rear_clear_m, rs);
    }
    // Reversing among people only into space seen free within the last seen_free.max_age_s (nobody never
    // tracked there), while someone remembered near the car is out of the laser's view now (may be behind
    // it). Where nobody was seen lately, or everyone near is tracked in front now, reversing is not gated
    // (the remembered-track and static rear checks above hold): people standing in front of a car whose
    // replan backs away from them must not trap it (the e2e "arrive" step stood 45 s).
    if (avoided.v < 0.0 && tel_.out_of_view_near > 0) {
      const double depth = seen_free_.rearSeenFreeDepth(pose, blind_.rearX(), blind_.halfWidth(), now);
      avoided.v = blind_.limitReverse(avoided.v, depth, 0.0);
      tel_.rear_clear_m = std::min(tel_.rear_clear_m, depth);
    }
    // Among people, reversing blind no faster than crowd_reverse_speed (blind_zone_guard.hpp); not blind
    // while a second laser's scans arrive (observeAuxScan: its tracks are in the memory the caps above use).
    const double crowd_reverse = blind_.options().crowd_reverse_speed;
    const bool rear_watched = !aux_scan_.ranges.empty() && now - aux_scan_.stamp <= opt_.scan_max_age_s;
    if (crowd_reverse > 0.0 && avoided.v < -crowd_reverse && static_map_ && !rear_watched &&
        blind_.rememberedOutOfViewWithin(pose, blind_.options().crowd_reverse_radius_m, now, -1.0) > 0)
      avoided.v = -crowd_reverse;
    // Pedestrians (seen now or remembered): the car must be able to stop before they can reach it.
    // The side check and the creep need "track = pedestrian": only with the static map (the tracker then
    // sees the unmapped returns only; without it the ends of parked cars are tracks too; bisnavd sets it
    // with control.static_relief, the default).
    const bool people_known = static_cast<bool>(static_map_);
    const GovernorTurn turn_now = people_known ? turnOf(est.phi) : GovernorTurn{};
    const GovernorResult g =
        governor_.limit(avoided.v, blind_, pose, now, turn_now, people_known ? turnOf(avoided.phi) : GovernorTurn{});
    avoided.v = g.v;
    tel_.governor_cap = g.limited ? g.cap : 1e9;
    tel_.governor_who[4] = -1.0;
    if (g.limited && g.first >= 0) {
      const BlindZoneGuard::Entry& e = blind_.entry(g.first);
      const Pose2 inv = pose.inverse();
      const Vec2 q = inv * e.position;
      const double c = std::cos(pose.theta), sn = std::sin(pose.theta);
      tel_.governor_who = {q.x(), q.y(), c * e.velocity.x() + sn * e.velocity.y(), -sn * e.velocity.x() + c * e.velocity.y(), now - e.seen};
    }
    // Stop band: the sub-models scale V_d (mu_V = V_d sig(D)), so with a pedestrian at contact and a
    // high desired speed the argmax still creeps at ~0.05 m/s (a moving car at contact). Once the
    // avoidance has braked below avoidance_stop_speed, hold the car still.
    // Not while the car is on its plan (flat mode) and every return within stop_band_unmapped_m is one
    // the static map explains: the planner cleared the path from those with its margin, and holding
    // still there traps the car next to a parked car it came within ~1 m of (each replan then starts
    // with a slow move the band zeroes: zara01 seed 1 stood blocked through 35 replans).
    const bool only_mapped_near = static_map_ && sel.mode == ControlMode::kFlat && unmapped_near_m_ > opt_.stop_band_unmapped_m;
    if (!only_mapped_near && std::fabs(avoided.v) < opt_.avoidance_stop_speed && std::fabs(avoided.v) < 0.5 * std::fabs(desired.v)) {
      tel_.stop_band = avoided.v != 0.0;
      avoided.v = 0.0;
    }
    // Held still (avoidance, governor or band): the wheels take the plan's steering. The avoidance's
    // steering at V = 0 is the argmax of a flat ridge, often full lock either way; the wheels wandered
    // lock to lock while the car waited (citr_front), so it set off swinging its sides, which the
    // governor's side check (rightly) held at rest. The plan's steering is where the car goes next.
    // The creep below still weighs the avoidance's own steering (avoidance_phi) against the plan's.
    const double avoidance_phi = avoided.phi;
    if (avoided.v == 0.0) avoided.phi = desired.phi;
    // Crowd creep (crowd_creep.hpp): forward, among people, the footprint's sweep over the stopping
    // distance + margin free of returns for the measured and the chosen steering, the governor agreeing.
    // Only with the observed motion (prediction on): a governor that predicts every pedestrian standing
    // does not stop the creep for someone walking towards the car (session 15, prediction off:
    // uni_examples 18 at-fault contacts, 12 not fresh, with the creep against 11, 3, without).
    const double u_creep = std::min(creep_.options().speed, desired.v);
    bool blinded = false;
    for (int k = 0; k < sectors_raw_.count; ++k) blinded = blinded || sectors_raw_.d[static_cast<std::size_t>(k)] <= 0.0;
    if (creepActive() && people_known && !blinded && desired.v > opt_.avoidance_stop_speed && avoided.v >= 0.0 &&
        avoided.v < u_creep && creep_.peopleNear(blind_, pose, now) > 0) {
      const Pose2 vehicle_from_map = pose.inverse();
      for (int i = 0; i < near_count_; ++i)
        near_vehicle_[static_cast<std::size_t>(i)] = vehicle_from_map * near_map_[static_cast<std::size_t>(i)];
      // The stored map's obstacle edges near the car too: a turning car's sides and rear swing where the
      // front laser does not look (aggressive seed 1: the rear corner swung into a parked car beside it
      // while creeping at full lock; the scan saw nothing there).
      const int n_points = appendStaticEdges(pose, near_count_);
      const double need = governor_.stoppingDistance(u_creep) + creep_.options().margin;
      auto sweep = [&](double phi) {
        const bool straight = std::fabs(phi) < 1e-3;
        return creep_.sweptFree(near_vehicle_, n_points, straight, straight ? Vec2::Zero() : model_->icr(phi), need);
      };
      const double free_now = sweep(est.phi);
      // The avoidance's steering first while it is dodging (moving: it steers around what the sectors
      // see), else the plan's (the avoidance's steering at V = 0 is the argmax of a flat ridge, often full
      // lock, and a turning car's sides sweep sideways); then the other one.
      const double first = avoided.v > 0.0 ? avoidance_phi : desired.phi;
      const double second = avoided.v > 0.0 ? desired.phi : avoidance_phi;
      // The creep speed for a steering: the unseen sides and rear swing sideways at most at the creep's
      // side_closing_max, for the measured (the wheels now) and that steering (crowd_creep.hpp, 4.).
      const double swing_now = creep_.sideSwingSpeedCap(turn_now.kappa, turn_now.icr_x);  // people_known: turnOf(est.phi)
      auto speedFor = [&](double ph) {
        const GovernorTurn tr = turnOf(ph);
        return std::min({u_creep, swing_now, creep_.sideSwingSpeedCap(tr.kappa, tr.icr_x)});
      };
      auto usable = [&](double fr, double ph) { return fr >= need - 1e-9 && speedFor(ph) >= opt_.avoidance_stop_speed; };
      double phi = first, free = std::min(free_now, sweep(first));
      if (!usable(free, first)) {
        const double free2 = std::min(free_now, sweep(second));
        if (usable(free2, second) || free < need - 1e-9) {
          phi = second;
          free = free2;
        }
      }
      tel_.creep_free_m = free;
      const double u_go = speedFor(phi);
      const GovernorTurn turn_phi = turnOf(phi);
      if (free >= need - 1e-9 && u_go < opt_.avoidance_stop_speed && avoided.v == 0.0 &&
          std::min(u_creep, creep_.sideSwingSpeedCap(turn_phi.kappa, turn_phi.icr_x)) >= opt_.avoidance_stop_speed) {
        avoided.phi = phi;  // only the wheels' present lock holds the creep: steer to its steering at rest first
      }
      if (free >= need - 1e-9 && u_go >= opt_.avoidance_stop_speed) {
        const GovernorResult gc = governor_.limit(u_go, blind_, pose, now, turn_now, turn_phi);
        if (gc.v >= opt_.avoidance_stop_speed) {
          avoided = {gc.v, phi};
          tel_.creep = true;
          tel_.stop_band = false;  // the creep overrides the band's zero
          tel_.governor_cap = gc.limited ? gc.cap : 1e9;
        }
      }
    }
    if (want_distribution_.load(std::memory_order_relaxed)) {
      avoidance_.fusedGrid(grid_);
      tel_.has_distribution = true;
      tel_.dist_v = grid_.v_cells;
      tel_.dist_phi = grid_.phi_cells;
      std::copy(grid_.values.begin(), grid_.values.end(), tel_.distribution.begin());
    }
  }
  // 8. Limiter.
  const LimitedCommand lc = limiter_.apply(avoided, dt, est.v);
  out = lc.command;
  // No compensator re-sync to the applied command (see FlatControlLaw::notifyApplied): the law's own
  // anti-windup bounds its lead over the measured state, and a large deviation hands over to the TTB.
  // 9. Replanning triggers.
  const bool at_end = sel.tau >= trajectory_->duration() - 1e-9;
  const bool people_near = static_map_ && creep_.peopleNear(blind_, pose, now) > 0;
  ReplanReason rr = monitor_.update({sel.frozen_for_s, out.v, desired.v, sel.dist, at_end, people_near}, dt);
  tel_.blocked_for_s = monitor_.blockedFor();
  // The crowd check (crowd_detour.hpp): pedestrians only where the static map tells them from parked cars.
  tel_.crowd_ahead = static_map_ ? crowd_.count(*trajectory_, sel.tau, blind_, now, static_map_.get()) : 0;
  if (!replan_pending_ && planner_ && crowd_.update(tel_.crowd_ahead, dt) && rr == ReplanReason::kNone)
    rr = ReplanReason::kCrowdAhead;
  if (rr != ReplanReason::kNone && !replan_pending_ && planner_) {
    ReplanRequest req;
    req.sequence = ++replans_;
    req.from = est;  // with its speed: the new plan starts moving (continuous hand-over, step 1)
    request_t_ = now;
    req.goal = opt_.goal;
    req.reason = rr;
    req.t = now;
    const bool remembered = detour_crowd_.n > 0 && now - detour_t_ <= opt_.crowd_detour.memory_s;
    if (rr == ReplanReason::kCrowdAhead) {
      fillCrowd(blind_, now, opt_.crowd_detour.max_age_s, req.crowd);
      if (remembered) appendCrowd(detour_crowd_, req.crowd);
      pending_crowd_ = req.crowd;
    } else if (remembered) {
      req.crowd = detour_crowd_;
    }
    if (req.crowd.n > 0) req.remaining_m = remainingLength(*trajectory_, sel.tau);
    pending_reason_ = rr;
    replan_pending_ = true;
    tel_.replan = rr;
    planner_(req);
  }
  // 10. Telemetry.
  tel_.mode = sel.mode;
  tel_.last_switch = sel.last_reason;
  tel_.last_switch_t = sel.last_switch_t;
  tel_.tau = sel.tau;
  tel_.tau_rate = sel.tau_rate;
  tel_.nominal = sel.reference.y;
  tel_.flat_point = model_->flatPoint(est);
  tel_.errors = sel.errors;
  tel_.dist = sel.dist;
  tel_.desired = desired;
  tel_.avoided = avoided;
  tel_.applied = out;
  tel_.limiter_flags = lc.flags;
  return finish(out);
}

}  // namespace bisnav
