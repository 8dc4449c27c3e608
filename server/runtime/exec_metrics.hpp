#pragma once
// Execution metrics of an autonomous run (issue 6 item 8), accumulated per control tick from the
// runner's telemetry and the simulator's ground truth. Buffers are reserved up front (reserve()),
// so add() does not allocate for runs up to the reserved length.
//   tracking: the TRUE pose of R against the reference state at tau (linear interpolation of the
//     trajectory samples), lateral = component normal to the reference heading; only on ticks in
//     flat mode while driving (no stop reason).
//   acceleration / jerk: finite differences of the TRUE speed v_F over the control period; a tick
//     is "speed-up" when a * v > 0 and "braking" otherwise, so each has its own limit
//     (vehicle a_max / j_max vs the limiter's a_brake_max / j_brake_max).
//   after_slowdown: the same maxima restricted to the ticks after the first avoidance slow-down
//     (avoided.v < 0.8 desired.v - 0.05), i.e. the catch-up the time control must keep smooth.
//     Their jerk is classified by the acceleration's sign (a v > 0 = speed-up, the former figure
//     `within_limits`) and, session 5, by what the jerk does: a BURST sample raises a speed-up
//     (a v > 0 and j v > 0) and is held to j_max; ending a speed-up or releasing a brake is bounded by
//     the braking jerk (`within_limits_bursts`, `jerk_burst_max`).
//   tick_us / localiser_us: wall time (not deterministic), p50 / p99 / max; tick_cpu_us: the control
//     thread's CPU time in the tick (excludes preemption by other processes on a loaded machine).
// Not thread-safe (the driver's thread).
#include <array>
#include <cstdint>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "navigation/core/trajectory.hpp"
#include "navigation/core/vehicle_state.hpp"
#include "navigation/kinematics/vehicle_params.hpp"
#include "server/runtime/mission_runner.hpp"

namespace bisnav {

class ExecMetrics {
 public:
  explicit ExecMetrics(const VehicleLimits& limits) : limits_(limits) {}
  void reserve(std::size_t ticks) {
    tick_us_.reserve(ticks);
    tick_cpu_us_.reserve(ticks);
    loc_us_.reserve(ticks);
  }
  // t: time since the start of the execution; truth: true state this tick; traj: the trajectory the
  // telemetry refers to (nullptr when none).
  void add(double t, double dt, const VehicleState& truth, const TickTelemetry& tel, const Trajectory* traj,
           double localiser_us);
  void write(nlohmann::json& m, std::uint64_t replans, bool reached) const;

 private:
  VehicleLimits limits_;
  bool have_prev_ = false, have_a_ = false;
  double prev_v_ = 0.0, prev_a_ = 0.0;
  Vec2 prev_p_ = Vec2::Zero();
  double path_ = 0.0, t_end_ = 0.0, t_arrived_ = -1.0;
  std::array<std::size_t, 3> mode_ticks_{};
  std::size_t drive_ticks_ = 0, switches_ = 0;
  bool have_mode_ = false;
  ControlMode last_mode_ = ControlMode::kFlat;
  double lat_ss_ = 0.0, lat_max_ = 0.0, head_ss_ = 0.0;
  std::size_t track_n_ = 0;
  double a_up_ = 0.0, a_brake_ = 0.0, j_up_ = 0.0, j_brake_ = 0.0;
  bool slowed_ = false;
  std::size_t slowdowns_ = 0;
  bool in_slowdown_ = false;
  double as_a_up_ = 0.0, as_a_brake_ = 0.0, as_j_up_ = 0.0, as_j_brake_ = 0.0, as_j_burst_ = 0.0, as_j_other_ = 0.0;
  double loc_ss_ = 0.0, loc_max_ = 0.0;
  std::size_t loc_n_ = 0;
  std::vector<double> tick_us_, tick_cpu_us_, loc_us_;
};

}  // namespace bisnav
