#pragma once
// Crowd detour (issue 6 §5 replanning with "the observed motion of pedestrians", session 11). The
// avoidance, the governor and the creep let the car through people one by one; a crowd that FILLS the
// lane ahead (students001: 10-27 pedestrians within 2 m of the next 30 m of the route; citr_front: a
// group of 8 walking head-on across the whole 8 m lane every 6.8 s, only 2-4 of them within 2 m of the
// path) holds the car for minutes, and once the car is inside it no replan helps (every way out is full
// of people too). The 180° laser sees such a crowd 20-50 m ahead, so the car can still take another way
// round it, as a driver would. The corridor is a car-park lane wide (4 m each side, session 12): people
// anywhere across the lane close it, not only those on the path's line.
//
// CrowdAheadMonitor counts the remembered pedestrians (the blind-zone memory: confirmed tracks, seen
// at most max_age_s ago) within corridor_half_width_m of the plan's flat-output path between skip_m and
// look_ahead_m of arc ahead of the nominal point. When the count stays >= min_pedestrians for persist_s
// it fires once (ReplanReason::kCrowdAhead) and then stays quiet for cooldown_s. The detour is planned
// by planReplan (replan_planner.hpp) on the current obstacle map with a disc of disc_radius_m round
// every remembered pedestrian (fillCrowd): the planner's own choice (reverse priced high) with at most
// max_reverse_m (3 m) of reversing unless the reverse gate holds (someone remembered out of view near the car),
// else forward only; taken only when it is at most max_extra_m longer than the rest of the current plan; otherwise the
// car keeps its plan.
// Once a detour is taken, its crowd is remembered for memory_s: every later replan (the car blocked,
// frozen, off its path) is planned round it first, so that it does not lead the car straight back into
// the crowd it went round (citr_front seed 2, session 12); only when there is no way round does that
// replan fall back to the ordinary sequence. A later crowd check adds its people to the remembered ones.
// Frames: map. No allocation; not thread-safe (the control loop).
#include <array>

#include "navigation/avoidance/blind_zone_guard.hpp"
#include "navigation/core/grid.hpp"
#include "navigation/core/trajectory.hpp"

namespace bisnav {

struct CrowdDetourOptions {
  bool enabled = true;
  int min_pedestrians = 6;            // remembered pedestrians in the corridor that make a crowd
  double corridor_half_width_m = 4.0; // m, each side of the path (half a car-park lane)
  double skip_m = 2.0;                // m of path ahead not counted (the avoidance's business)
  double look_ahead_m = 45.0;         // m of path ahead counted (the laser sees 50 m)
  double max_age_s = 2.0;             // s, sightings older than this do not count
  double persist_s = 1.0;             // s the count must hold before the check fires
  double cooldown_s = 20.0;           // s of silence after a firing (taken or not)
  double disc_radius_m = 1.2;         // m, obstacle disc round each pedestrian for the detour plan
  double max_extra_m = 60.0;          // m, a detour longer than the rest of the plan by more is refused
  double memory_s = 60.0;             // s a taken detour's crowd stays in the later replans (0 = not kept)
  // m, the most a detour (and a replan round a remembered crowd) may reverse (at most the replan policy's
  // max_reverse_m); a longer one is planned forward only. A detour planned at the start covers the rest of
  // the route: arriving from the other side it ended by reversing its last ~9 m onto the goal through the
  // goal area's people, unseen (aggressive seeds 11, 15, 20: 6 of 12 at-fault contacts at 0.47-0.97 m/s).
  double max_reverse_m = 3.0;
};

// The pedestrians handed to the detour planner (positions, map frame).
struct CrowdSnapshot {
  static constexpr int kCapacity = 128;
  std::array<Vec2, kCapacity> positions{};
  int n = 0;
};

class CrowdAheadMonitor {
 public:
  explicit CrowdAheadMonitor(const CrowdDetourOptions& options = {}) : opt_(options) {}

  // Pedestrians of `memory` seen at most max_age_s before `now` within the corridor of `trajectory`
  // between skip_m and look_ahead_m of arc ahead of the sample at nominal time `tau`. With the static
  // map (`map`, the plans' distance field), only those with a free straight line to a path point within
  // the corridor: people behind a row of parked cars or a wall (on a pavement, in the next aisle) are
  // not in the lane, however near.
  int count(const Trajectory& trajectory, double tau, const BlindZoneGuard& memory, double now,
            const DistanceField* map = nullptr) const;
  // One tick with this tick's count: true when the check fires (count held >= min_pedestrians for
  // persist_s, not within cooldown_s of the last firing).
  bool update(int count, double dt);
  void reset() { held_s_ = 0.0; cooldown_s_ = 0.0; }
  const CrowdDetourOptions& options() const { return opt_; }

 private:
  CrowdDetourOptions opt_;
  double held_s_ = 0.0;
  double cooldown_s_ = 0.0;
};

// Every pedestrian of `memory` seen at most max_age_s before `now` (the crowd the detour keeps clear of).
void fillCrowd(const BlindZoneGuard& memory, double now, double max_age_s, CrowdSnapshot& out);
// Appends the positions of `from` to `to` while it has room.
void appendCrowd(const CrowdSnapshot& from, CrowdSnapshot& to);

// Arc length (m) of the plan's flat-output path left after nominal time tau.
double remainingLength(const Trajectory& trajectory, double tau);

}  // namespace bisnav
