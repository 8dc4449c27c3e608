#pragma once
// Pedestrian speed governor (issue 6, session 5; a design addition beyond the paper §3). The Bayesian
// avoidance scales the desired speed by the sector distances, which cannot tell whether the car can
// still STOP before a pedestrian who steps into its way: a car catching up at 0.9-1.4 m/s (TTB / frozen)
// was still moving when a pedestrian walked into its front (the at-fault rule, drivers/sim/collision.hpp:
// the car's body velocity along the contact normal > 0.05 m/s).
//
// The governor caps |V| (front-wheel speed, either sign) so that the car, braking from the capped speed
// after a dead time lag_s (speed servo + scan period + tick) at decel, comes to rest before its LEADING
// face (front bumper forward, rear bumper in reverse) meets the space a tracked or remembered pedestrian
// can reach in that time. Each pedestrian (the blind-zone guard's memory: confirmed tracks, those in the
// laser's field refreshed every scan, the others remembered for memory_s) is predicted at constant
// velocity from its last sighting (at most horizon_s ahead of it) inside a disc of radius
//   radius + margin + min(max_spread, spread_mps * age) + 0.5 * accel * t^2      (bounded acceleration)
// at t in [0, T(u)], T(u) = lag_s + u / decel, sampled at `samples` + 1 instants. The car's leading face
// at t is x_lead(t) = front_x + s(t) (reverse: rear_x - s(t)), s(t) = u t (t <= lag_s), then braking.
// A pedestrian conflicts when its disc reaches the face's zone (face_depth behind the face, the car's
// half width + lateral_margin): a car driving straight is not at fault for a pedestrian walking into its
// side, so pedestrians only beside the car do not limit it. The cap is the largest u <= |V| without a
// conflict (bisection, the conflict grows with u); speeds below stop_speed become 0.
// Forward, only sightings at most forward_fresh_s old count: the front laser (180 deg on the front
// bumper) sees the whole half-plane ahead of the front face, so a pedestrian who is not seen is beside
// or behind the car and must cross into that half-plane, in view, before the front face can reach him
// (the tracker picks him up there; the avoidance sees him at once). Reverse: every remembered sighting
// (nothing behind the car is ever in view).
// Sides (session 6): a turning car's sides move sideways (bi-steering: the rear swings out opposite to the
// front), and a pedestrian walking into a side that closes on him at > 0.05 m/s is the car's fault
// (aggressive / students001: side contacts at x -0.33..1.23 m, 0.05-0.15 m/s, steering 0.09-0.35 rad,
// car 0.17-0.7 m/s). With the turn given (GovernorTurn: yaw rate per metre of front-wheel travel and the
// ICR's x), a pedestrian whose disc reaches a side band (|y| <= half width + the disc, x within the
// footprint +- the disc) at t conflicts when the side's lateral velocity towards him,
// u(t) kappa (x_side - icr_x), exceeds side_closing_max at some x_side of the footprint within the disc's
// reach (x within the disc's centre +- its radius; session 13) (u(t): the speed after the dead time and braking).
// Every sighting up to side_max_age_s old counts for the sides (session 8; it was the 2 s prediction
// horizon, and a pedestrian standing beside the stopped car out of view was forgotten before it set off).
// By construction a car that obeys the cap is at rest when a pedestrian whose motion stays within the
// model reaches its leading face; a pedestrian faster or more erratic than the model, or never tracked
// (outside the laser's field and never seen), is not covered.
// Frames: map (memory), R frame of the car (faces). No allocation; not thread-safe (control loop).
#include "navigation/avoidance/blind_zone_guard.hpp"
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct PedestrianGovernorOptions {
  bool enabled = true;
  double decel = 0.8;           // m/s^2, braking the car surely achieves (the CyCab servo: a_max both ways)
  double lag_s = 0.5;           // s, speed servo (0.3) + scan period (0.14) + control tick
  double radius = 0.3;          // m, pedestrian radius (the track is the visible arc's centroid)
  double margin = 0.1;          // m, kept between the disc and the face
  double accel = 0.5;           // m/s^2, deviation from constant velocity a pedestrian may show
  double spread_mps = 0.3;      // m/s, growth of the uncertainty with the age of the sighting
  double max_spread = 1.0;      // m, cap of that growth
  double horizon_s = 2.0;       // s, constant-velocity prediction at most this far from the sighting
  double lateral_margin = 0.1;  // m, beyond the car's half width
  double face_depth = 0.4;      // m, depth of the leading-face zone behind the face
  double forward_fresh_s = 1.0; // s, forward: only sightings at most this old (see the header comment)
  double stop_speed = 0.05;     // m/s, caps below this become 0 (a closing speed at or below 0.05 m/s is not at fault)
  double side_closing_max = 0.04;  // m/s, lateral speed of a side towards a pedestrian who can reach it (< the 0.05 rule)
  double side_max_age_s = 8.0;  // s, sightings this old still count for the sides (the runner sets the blind-zone memory's memory_s)
  int samples = 8;              // time samples over [0, T]
  int iterations = 10;          // bisection steps
  bool use_velocity = true;     // false: every pedestrian predicted standing (the "prediction off" comparison)
  double sensing_lag_s = 0.2;   // s, scan period (0.14) + control tick: the part of lag_s that is not the servo
};

// The options fitted to a vehicle (session 8; the defaults above are the CyCab's): never assume more
// braking than the vehicle's declared a_max (its drive's servo saturates there, both ways: decel =
// min(decel, a_max)), nor a shorter dead time than its speed servo's lag plus the sensing lag (lag_s =
// max(lag_s, servo_tau_s + sensing_lag_s)). For the CyCab (a_max 0.8, servo 0.3 s) both stay as they are;
// a vehicle that brakes at 0.5 m/s^2 or lags 0.6 s gets a longer stopping envelope.
PedestrianGovernorOptions governorFittedTo(PedestrianGovernorOptions options, double a_max, double servo_tau_s);

// The car's turn for the side check: forward yaw rate per metre of front-wheel travel (rad/m, > 0 counter-
// clockwise; = +-1 / |F - ICR|) and the x of the ICR in the R frame. kappa = 0: straight (no side motion).
struct GovernorTurn {
  double kappa = 0.0;
  double icr_x = 0.0;
};

struct GovernorResult {
  double v = 0.0;        // m/s, the capped signed speed
  double cap = 0.0;      // m/s, |V| allowed (>= |input| when not limiting)
  bool limited = false;  // the cap lowered |V|
  int conflicts = 0;     // pedestrians in conflict at the input speed
  int first = -1;        // memory index of the first pedestrian in conflict at the input speed (diagnostics), -1: none
};

class PedestrianGovernor {
 public:
  // front_x / rear_x: x of the front / rear bumper in the R frame; half_width: m.
  PedestrianGovernor(const PedestrianGovernorOptions& options, double front_x, double rear_x, double half_width);

  // v: signed desired speed (after the avoidance). memory: the pedestrians (blind_zone_guard.hpp).
  // turn_a / turn_b: the turns to check the sides for (e.g. the measured and the commanded steering; the
  // worse counts); default straight.
  GovernorResult limit(double v, const BlindZoneGuard& memory, const Pose2& map_from_vehicle, double now,
                       const GovernorTurn& turn_a = {}, const GovernorTurn& turn_b = {}) const;
  // Stopping distance (m) from speed u >= 0 under the model (dead time, then decel).
  double stoppingDistance(double u) const { return u * opt_.lag_s + u * u / (2.0 * opt_.decel); }
  const PedestrianGovernorOptions& options() const { return opt_; }
  void setUseVelocity(bool on) { opt_.use_velocity = on; }
  bool usesVelocity() const { return opt_.use_velocity; }

 private:
  bool conflict(double u, double sign, const BlindZoneGuard& memory, const Pose2& vehicle_from_map, double now,
                const GovernorTurn (&turns)[2], int* count, int* first = nullptr) const;
  double sideClosing(double x_rel, double rho, double y_rel, double speed, double sign, const GovernorTurn (&turns)[2]) const;
  PedestrianGovernorOptions opt_;
  double front_x_, rear_x_, half_width_;
};

}  // namespace bisnav
