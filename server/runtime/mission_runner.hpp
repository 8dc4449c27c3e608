#pragma once
// The per-tick execution pipeline the onboard server runs (architecture.md "One control tick"; issue 6
// item 6): localisation -> perception (sectors + moving-obstacle tracks) -> selector (flat / ttb /
// frozen, time control) -> law (FlatControlLaw or TrajectoryTrackingBehaviour) -> avoidance (Bayesian
// fusion; the law's command is the desired command) -> limiter (const table) -> command.
//
// Timing: the runner reads time from the injected Clock only (tick duration, staleness).
// Stale inputs: odometry older than odometry_max_age_s, or no scan for scan_max_age_s -> the stop
// command (through the limiter, braking) and the reason in the telemetry.
// Replanning: when the ReplanMonitor fires, the runner calls the planner callback ONCE with a
// ReplanRequest and keeps driving (the callback must not block: post the request to a worker). The
// worker hands the new trajectory back with offerTrajectory() from any thread; the next tick picks it
// up (a pointer swap under a short mutex), restarts the selector at tau = 0 and re-initialises the
// flat law from the measured state, so the switch-over is smooth (the limiter bounds the rest).
// Telemetry: an immutable fixed-size snapshot per tick (latestTelemetry() returns a copy).
//
// Avoidance input: raw sector ranges, or with setStaticMap() and while in flat mode (the car on the
// plan the planner cleared) the returns the static map explains relieved (static_relief.hpp); the
// tracker sees only unmapped returns; then the moving-obstacle prediction shortens the sectors.
// Reversing (the laser looks forward only): the avoided speed is capped by the blind-zone guard
// (blind_zone_guard.hpp) from the tracks seen before they left the laser's field. Either way the
// pedestrian governor (pedestrian_governor.hpp) then caps |V| so the car can stop before a tracked or
// remembered pedestrian can reach its leading face (then the stop band). Among people, a forward speed
// the avoidance scaled below the creep speed is raised to it when the swept footprint is free and the
// governor allows it (crowd_creep.hpp).
// Memory: every buffer is allocated in the constructor and start(); tick() does NOT allocate (checked
// by tests/unit/control/mission_runner_alloc_test.cpp with a counting global operator new) as long as
// the Localiser does not (OdometryLocaliser does not; a SLAM localiser allocates per scan - see
// docs/execution.md) and the planner callback does not.
// Thread-safety: tick() from one control thread; offerTrajectory()/latestTelemetry() from any thread.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "navigation/avoidance/bayesian_avoidance.hpp"
#include "navigation/avoidance/blind_zone_guard.hpp"
#include "navigation/avoidance/crowd_creep.hpp"
#include "navigation/avoidance/pedestrian_governor.hpp"
#include "navigation/avoidance/seen_free_memory.hpp"
#include "navigation/avoidance/static_relief.hpp"
#include "navigation/control/command_limiter.hpp"
#include "navigation/control/control_law_selector.hpp"
#include "navigation/control/flat_control_law.hpp"
#include "navigation/control/replan_monitor.hpp"
#include "navigation/control/trajectory_tracking_behaviour.hpp"
#include "navigation/core/clock.hpp"
#include "navigation/core/command.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/odometry.hpp"
#include "navigation/core/trajectory.hpp"
#include "navigation/perception/sectors.hpp"
#include "navigation/perception/tracks.hpp"
#include "server/runtime/crowd_detour.hpp"

namespace bisnav {

// Where the car is (map frame, pose of R). update() is called once per tick.
class Localiser {
 public:
  virtual ~Localiser() = default;
  virtual const char* name() const = 0;
  // odometry_pose: dead-reckoned pose in the odometry frame; scan: non-null when a new scan arrived.
  virtual Pose2 update(const OdometrySample& odometry, const OdometryPose& odometry_pose, const LaserScan* scan) = 0;
};

// Dead reckoning only: map_from_vehicle = map_from_odom * odom_from_vehicle with map_from_odom fixed
// at start (the start pose in the map). No drift correction. Named so: "odometry".
class OdometryLocaliser final : public Localiser {
 public:
  explicit OdometryLocaliser(const Pose2& map_from_odom) : map_from_odom_(map_from_odom) {}
  const char* name() const override { return "odometry"; }
  Pose2 update(const OdometrySample&, const OdometryPose& p, const LaserScan*) override {
    return map_from_odom_ * p.odom_from_vehicle;
  }

 private:
  Pose2 map_from_odom_;
};

enum class StopReason : std::uint8_t { kNone, kNoTrajectory, kStaleOdometry, kStaleScan, kArrived, kInvalidState, kOperator };
const char* stopReasonName(StopReason r);

struct MissionRunnerOptions {
  double odometry_max_age_s = 0.2;
  double scan_max_age_s = 0.5;
  Pose2 goal;                          // R pose, map frame
  double goal_position_tol_m = 0.3;
  double goal_heading_tol_rad = 0.2;
  double arrive_speed = 0.05;          // m/s, |v| below which the car counts as stopped at the goal
  bool use_avoidance = true;
  double avoidance_stop_speed = 0.1;   // m/s, an avoided |V| below this (and below V_d / 2) becomes 0
  double stop_band_unmapped_m = 2.5;   // ... unless in flat mode every return this near is explained by the static map
  bool publish_distribution = false;   // fill TickTelemetry::distribution every tick
  SectorOptions sectors;
  StaticReliefOptions static_relief;   // used once setStaticMap() gave a map
  AvoidanceOptions avoidance;
  TrackerOptions tracker;
  BlindZoneOptions blind_zone;         // reverse speed cap from remembered tracks (blind_zone_guard.hpp)
  SeenFreeOptions seen_free;           // reverse only into space the laser saw free recently (seen_free_memory.hpp)
  PedestrianGovernorOptions governor;  // |V| so the car can stop before any tracked pedestrian reaches it (pedestrian_governor.hpp)
  CreepOptions creep;                  // forward creep among people when the avoidance asks for less (crowd_creep.hpp)
  SelectorOptions selector;
  FlatLawOptions flat_law = [] {
    FlatLawOptions o;
    o.max_v_lead = 0.3;  // speed anti-windup on (the runner no longer re-syncs the compensator)
    return o;
  }();
  TtbOptions ttb;
  ReplanOptions replan;
  CrowdDetourOptions crowd_detour;     // replan round a crowd that fills the path ahead (crowd_detour.hpp); needs the static map
  CommandLimitTable limits;
  // The drive's speed servo as the limiter predicts it (command_limiter.hpp "servo guard"); tau_s is the
  // identified speed-servo time constant (the same actuator_lag.speed_s as flat_law.speed_lead_s); 0 = off.
  SpeedServoModel speed_servo;
};

struct ReplanRequest {
  std::uint64_t sequence = 0;
  VehicleState from;       // the current estimated state
  Pose2 goal;
  ReplanReason reason = ReplanReason::kNone;
  double t = 0.0;          // s, clock time of the request
  // kCrowdAhead: the remembered pedestrians to keep clear of (with the crowd of a detour taken within
  // CrowdDetourOptions::memory_s), and the arc length left on the current plan (a detour longer by more
  // than max_extra_m is refused). Any other reason: the crowd of a detour taken within memory_s (else
  // empty), to be planned round first, and remaining_m with it (crowd_detour.hpp).
  CrowdSnapshot crowd;
  double remaining_m = 0.0;
};
using PlannerCallback = std::function<void(const ReplanRequest&)>;

struct TickTelemetry {
  static constexpr int kMaxSectors = SectorDistances::kMaxSectors;
  static constexpr int kMaxGrid = 26 * 17;
  std::uint64_t tick = 0;
  double t = 0.0;                         // s, clock
  Pose2 pose;                             // R, map frame (estimate)
  double phi = 0.0, v = 0.0;              // measured
  ControlMode mode = ControlMode::kFlat;
  SwitchReason last_switch = SwitchReason::kNone;
  double last_switch_t = 0.0;
  double tau = 0.0, tau_rate = 1.0;
  Vec2 nominal = Vec2::Zero();            // H*(tau)
  Vec2 flat_point = Vec2::Zero();         // H of the estimate
  TtbErrors errors;
  double dist = 0.0;
  Command desired;                        // from the law
  Command avoided;                        // after the avoidance
  Command applied;                        // after the limiter
  std::uint8_t limiter_flags = 0;
  int sector_count = 0;
  std::array<double, kMaxSectors> sectors{};          // m, effective (after prediction)
  std::array<double, kMaxSectors> sectors_raw{};      // m, from the scan
  int scan_returns = 0, mapped_returns = 0;           // of the last scan (static relief)
  int moving_tracks = 0;
  double min_ttc_s = 1e9;
  double rear_clear_m = 1e9;              // blind-zone guard: free distance behind the rear bumper (also the seen-free depth when reversing)
  int remembered_tracks = 0;
  double governor_cap = 1e9;              // m/s, |V| the pedestrian governor allowed (1e9 = not limiting)
  std::array<double, 5> governor_who{0.0, 0.0, 0.0, 0.0, -1.0};  // the first pedestrian the governor stopped for: x, y, vx, vy (R frame, m, m/s), age (s); age < 0: none
  double fused_v = 0.0;                   // m/s, the Bayesian fusion's V before the reverse guards, governor and stop band
  bool stop_band = false;                 // the stop band zeroed the command this tick
  double blocked_for_s = 0.0;             // s, the replan monitor's blocked time
  bool creep = false;                     // the crowd creep set the speed this tick (crowd_creep.hpp)
  double creep_free_m = -1.0;             // m, swept free length ahead checked for the creep (-1 = not checked)
  int out_of_view_near = 0;               // remembered pedestrians near the car out of the laser's view (reverse gate)
  int crowd_ahead = 0;                    // remembered pedestrians in the corridor of the path ahead (crowd_detour.hpp)
  bool has_distribution = false;
  int dist_v = 0, dist_phi = 0;
  std::array<float, kMaxGrid> distribution{};
  StopReason stop = StopReason::kNone;
  ReplanReason replan = ReplanReason::kNone;          // fired this tick
  std::uint64_t replans = 0;
  std::uint64_t trajectory_id = 0;
  bool arrived = false;
  double tick_us = 0.0;                   // wall duration of this tick (steady clock)
  double tick_cpu_us = 0.0;               // CPU time of the calling thread in this tick (load-independent)
};

// Points on the edges of a body-frame polygon, at most spacing_m apart (every vertex included).
std::vector<Vec2> footprintOutline(const std::vector<Vec2>& polygon, double spacing_m);

// Free travel (m of F) from `from` at constant steering phi in `direction` (+1 forward, -1 reverse) before
// a point of `outline` (body frame) comes within hit_m of an obstacle of `field`; +inf beyond range_m.
// Sphere tracing along the model's exact arc. The runner caps reverse speed with it at the measured and
// the commanded steering: BlindZoneGuard::rearStaticClearance's rays look straight back, and a turning
// car's rear corner swings sideways (aggressive seed 15: reversing out of a parking slot at 0.21 m/s
// with the wheels turned, its rear corner met the next parked car). No allocation.
double sweptStaticClearance(const VehicleModel& model, const VehicleState& from, double phi, int direction,
                            const std::vector<Vec2>& outline, const DistanceField& field, double hit_m, double range_m);

class MissionRunner {
 public:
  MissionRunner(std::shared_ptr<const VehicleModel> model, std::unique_ptr<Localiser> localiser,
                const MissionRunnerOptions& options, const Clock& clock, PlannerCallback planner = {});

  // Hand a trajectory to the runner (from any thread). The first one starts the execution.
  void offerTrajectory(std::shared_ptr<const Trajectory> trajectory);
  // One control tick. dt: control period (s). Returns the command to send.
  Command tick(double dt, const OdometrySample& odometry, const OdometryPose& odometry_pose, const LaserScan* scan);
  // A scan of a second laser (e.g. one on the rear bumper facing back; its mount in scan.vehicle_from_laser),
  // used at the next tick for what the front laser cannot see: its returns (without those the static map
  // explains) are tracked by a tracker of their own, whose pedestrians enter the blind-zone memory (so the
  // governor's reverse and side checks and the reverse cap hold for people behind and beside the car), and
  // it marks space seen free (seen-free memory) and clears remembered sightings it looks through. It does
  // not enter the avoidance's sectors (paper §3: the front laser's field). Optional: without it nothing
  // changes. Control thread, before tick(); copies the scan (allocates only when a scan is larger than any before).
  void observeAuxScan(const LaserScan& scan);

  TickTelemetry latestTelemetry() const;
  const TickTelemetry& lastTelemetry() const { return tel_; }  // control thread only
  bool arrived() const { return arrived_; }
  // The crowd creep can act: enabled, and with the observed motion (the governor is one of its safety
  // conditions; one that predicts every pedestrian standing does not stop it for someone walking in).
  bool creepActive() const { return creep_.options().enabled && governor_.usesVelocity(); }
  void requestDistribution(bool on) { want_distribution_.store(on, std::memory_order_relaxed); }
  // Observed pedestrian motion on / off: the sectors' TTC shortening (tracks.hpp) and the governor's
  // constant-velocity prediction (off: every tracked pedestrian is predicted standing, with the accel bound).
  void setPrediction(bool on) {
    tracker_.setPredict(on);
    aux_tracker_.setPredict(on);
    governor_.setUseVelocity(on);
  }
  // The static map the plans are made on (navigation/avoidance/static_relief.hpp): returns it explains
  // enter the avoidance relieved. nullptr (default) = every return raw. Control thread, before ticking
  // (allocates: the map's obstacle-edge mask for the crowd creep's sweep is computed here, once).
  void setStaticMap(std::shared_ptr<const DistanceField> field);
  // With the static map, tracks are unmapped returns only (pedestrians); without it the ends of parked
  // cars are tracks too, so the crowd creep, the governor's side check, the longer "blocked" wait among
  // people and forward_first replans are off (bisnavd sets the map with control.static_relief, the default).
  bool hasStaticMap() const { return static_cast<bool>(static_map_); }
  const MissionRunnerOptions& options() const { return opt_; }
  // The governor as fitted to the vehicle (governorFittedTo: the limits' a_max, the speed servo's lag).
  const PedestrianGovernorOptions& governorOptions() const { return governor_.options(); }
  const BlindZoneOptions& blindZoneOptions() const { return blind_.options(); }
  std::uint64_t replans() const { return replans_; }
  bool replanPending() const { return replan_pending_; }
  // The planner could not serve the last request: allow the monitor to request again (after its
  // cooldown). Control thread only.
  void replanFailed() { replan_pending_ = false; }

 private:
  Command stopCommand(StopReason r, double dt);
  GovernorTurn turnOf(double phi) const;
  // Appends the stored map's obstacle-edge cells (static_edge_) within 3.5 m of R (R frame) to
  // near_vehicle_ after `count` points (capacity-bounded, no allocation); returns the new count. The
  // creep's sweep uses them.
  int appendStaticEdges(const Pose2& pose, int count);

  std::shared_ptr<const VehicleModel> model_;
  std::unique_ptr<Localiser> localiser_;
  MissionRunnerOptions opt_;
  const Clock& clock_;
  PlannerCallback planner_;
  FootprintBox box_;  // the vehicle's footprint box (R frame), for the guards below

  FlatControlLaw law_;
  TrajectoryTrackingBehaviour ttb_;
  ControlLawSelector selector_;
  BayesianAvoidance avoidance_;
  MovingObstacleTracker tracker_;
  MovingObstacleTracker aux_tracker_;  // the second laser's (observeAuxScan); ids apart from tracker_'s
  // What every laser's scan does to the pedestrian memories: `tracker` tracks `returns` (the scan, or its
  // returns the static map does not explain), the blind-zone guard takes its tracks, and the scan's beams
  // clear remembered sightings they look through and mark space seen free.
  void trackAndRemember(const LaserScan& scan, const LaserScan& returns, MovingObstacleTracker& tracker, const Pose2& pose,
                        double now);
  BlindZoneGuard blind_;
  PedestrianGovernor governor_;
  SeenFreeMemory seen_free_;
  CrowdCreep creep_;
  ReplanMonitor monitor_;
  CrowdAheadMonitor crowd_;
  CommandLimiter limiter_;
  DistributionGrid grid_;

  mutable std::mutex slot_mutex_;
  std::shared_ptr<const Trajectory> offered_;      // guarded by slot_mutex_
  std::shared_ptr<const Trajectory> trajectory_;   // control thread
  mutable std::mutex tel_mutex_;
  TickTelemetry published_;                         // guarded by tel_mutex_
  TickTelemetry tel_;

  std::shared_ptr<const DistanceField> static_map_;
  std::vector<std::uint8_t> static_edge_;  // per cell of static_map_: 1 = an obstacle cell with a free 4-neighbour
  StaticReliefStats relief_stats_;
  double unmapped_near_m_ = 0.0;       // m, nearest unexplained return of the last scan (0 = none known yet / blinded)
  LaserScan unmapped_scan_;           // the scan without the returns the static map explains (tracker input)
  LaserScan aux_scan_, unmapped_aux_;  // the second laser's latest scan (observeAuxScan) and its unmapped returns
  bool aux_pending_ = false;          // aux_scan_ not used by a tick yet
  std::vector<Vec2> outline_;         // body-frame points on the footprint's edges <= 0.2 m apart (reverse sweep)
  std::vector<Vec2> near_map_;        // returns of the last scan near the car, map frame (creep), capacity fixed
  std::vector<Vec2> near_vehicle_;    // the same in the current R frame, recomputed per tick
  int near_count_ = 0;
  SectorDistances sectors_;
  SectorDistances sectors_raw_;
  SectorDistances sectors_relieved_;
  Pose2 vehicle_from_laser_;
  PredictionSummary prediction_;
  double last_scan_t_ = -1e9;
  bool first_tick_ = true;
  bool arrived_ = false;
  bool replan_pending_ = false;
  ReplanReason pending_reason_ = ReplanReason::kNone;
  CrowdSnapshot pending_crowd_;  // the crowd of the pending kCrowdAhead request
  CrowdSnapshot detour_crowd_;   // the crowd of the last detour taken (crowd_detour.hpp memory_s)
  double detour_t_ = -1e9;       // s, clock time that detour was taken
  double request_t_ = -1.0;  // s, clock time of the last replan request (hand-over window); < 0: none
  static constexpr double kHandOverSlackS = 2.0;  // s, beyond the time since the request (the car may have been slowed or sped up)
  std::uint64_t replans_ = 0;
  std::uint64_t tick_count_ = 0;
  std::atomic<bool> want_distribution_{false};
};

}  // namespace bisnav
