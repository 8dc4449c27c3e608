#pragma once
// Crowd creep (issue 6, session 6; a design addition beyond the paper §3). The §3 sub-models scale the
// desired speed, mu_V = V_d sig(D): a pedestrian 2.2 m ahead leaves 0.23 V_d, 1.5 m about 0.05 V_d.
// In a dense crowd someone is always that near, so the avoided speed sits below the runner's stop band
// (0.1 m/s) and the car never moves: the plan's reference is held back (flat-mode time control), V_d
// stays 0.15-0.3 m/s, the avoidance scales it to 0.02-0.06, the band makes it 0 (students001 /
// aggressive seed 1: 28-38 s of 240 s stood still with nothing within 1.3 m ahead; citr_front's
// deadlock has the same shape). Standing is not needed for safety there: the car is not at fault when
// it is at rest at contact, and it only has to be ABLE to stop before what it can reach.
//
// The creep lets the car move forward at `speed` (or V_d if lower) when the avoidance asked for less,
// under four conditions checked every tick:
//  1. people around: a pedestrian track seen within people_fresh_s is within people_radius of R (a
//     crowd opens; a static blocker - the blocked-lane van - never does, and keeps the §3 behaviour);
//  2. swept free: the footprint grown by lateral_margin, moved forward along the arc of the steering
//     (about its instantaneous centre of rotation, both for the measured and the commanded steering)
//     over the stopping distance from the creep speed + margin, contains no return of the last scan
//     (every return: pedestrians, parked cars, whatever the static map says; a blinded laser = no creep);
//  3. the pedestrian governor (pedestrian_governor.hpp) allows the creep speed (a tracked pedestrian
//     who can reach the front face within the stopping time stops it as before);
//  4. (session 7) the sides and the rear do not swing sideways faster than side_closing_max: a turning
//     car's footprint turns about the ICR, a point at x (R frame) moves sideways at u kappa |x - icr_x|,
//     and every point of the sides and the rear (x <= front_x) is outside the front laser's field, so a
//     pedestrian there may never have been seen (students001 with the creep: side / rear-corner contacts
//     at 0.07-0.13 m/s while creeping at 0.2-0.3 m/s with a turn, one never in the field, one last seen
//     6 s before). The creep speed is capped so that such a pedestrian meets a side closing at most at
//     side_closing_max (< the at-fault rule's 0.05 m/s, drivers/sim/collision.hpp); a straight creep
//     moves the sides along themselves and is not capped.
// Forward only: nothing behind the car is in the laser's field.
// sweptFree() is the geometric part (pure, no allocation); the runner combines the four conditions.
// Frames: the R frame of the car (x forward). Not thread-safe (control loop).
#include <vector>

#include "navigation/avoidance/blind_zone_guard.hpp"
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct CreepOptions {
  bool enabled = true;          // scenario driver key crowd_creep, bisnavd control.crowd_creep (on by default since
                                // session 15; off in sessions 6-14: docs/execution.md "Session 15")
  double speed = 0.3;            // m/s, creep speed (stops within 0.21 m: 0.5 s dead time, then 0.8 m/s^2)
  double margin = 0.3;           // m, free length required beyond the stopping distance
  double lateral_margin = 0.15;  // m, the footprint grown by this on every side for the sweep
  double people_radius = 6.0;    // m, a pedestrian track this near R (seen within people_fresh_s) = a crowd
  double people_fresh_s = 1.0;   // s
  double step_m = 0.05;          // m, sampling of the sweep (arc length of the point farthest from the centre)
  double side_closing_max = 0.04;  // m/s, sideways speed of the unseen sides / rear (by default the governor's side bound)
};

class CrowdCreep {
 public:
  // The car's footprint box in the R frame: rear_x < 0 < front_x, half_width.
  CrowdCreep(const CreepOptions& options, double rear_x, double front_x, double half_width);

  // Free length (m, capped at max_len) the grown footprint can move forward before one of `points`
  // (R frame) is inside it. icr: instantaneous centre of rotation (R frame) for a turning car; straight
  // = translation along +x. Arc length measured at the front bumper's centre. 0 when a point is inside
  // the grown footprint already.
  double sweptFree(const std::vector<Vec2>& points, int count, bool straight, const Vec2& icr, double max_len) const;
  // Pedestrians (the blind-zone guard's memory) seen within people_fresh_s whose last position is within
  // people_radius of R (condition 1).
  int peopleNear(const BlindZoneGuard& memory, const Pose2& map_from_vehicle, double now) const;
  // Condition 4: the largest front-wheel speed (m/s) at which no point of the footprint with x in
  // [rear_x, front_x] moves sideways faster than side_closing_max, for a turn of kappa rad per metre of
  // front-wheel travel about an ICR at x = icr_x (R frame; pedestrian_governor.hpp's GovernorTurn);
  // +infinity when kappa = 0 (straight).
  double sideSwingSpeedCap(double kappa, double icr_x) const;
  const CreepOptions& options() const { return opt_; }

 private:
  bool inside(const Vec2& p) const;
  CreepOptions opt_;
  double rear_x_, front_x_, half_width_;
};

}  // namespace bisnav
