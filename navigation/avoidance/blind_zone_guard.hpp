#pragma once
// Blind-zone guard for reversing (issue 6, session 4; a design addition beyond the paper). The
// CyCab's only laser looks forward (180 deg on the front bumper), so the Bayesian avoidance (paper §3)
// knows nothing behind the car: a plan that reverses through a crowd was driven blind (students001,
// aggressive, citr_front: most at-fault contacts were the rear bumper at ~0.47 m/s in reverse).
//
// The guard remembers the moving-obstacle tracker's confirmed tracks (pedestrians, moving or
// standing; map frame) for memory_s after they were last seen, so a pedestrian who walked out of the
// laser's field beside or behind the car is still accounted for. For a reversing car it predicts each
// remembered obstacle at constant velocity (for at most horizon_s since it was seen) with an
// uncertainty radius radius + spread_mps * age, and returns the free distance behind the rear bumper
// in the car's corridor (half width + lateral_margin + the radius). limitReverse() caps the reverse
// speed so that the car can stop within that distance: |v| <= the root of
// v^2 / (2 decel) + v lag_s = clearance - stop_distance (0 at or below stop_distance).
// With the static map (the plans' DistanceField) the parked cars / walls behind count too:
// rearStaticClearance() marches rays back from 5 points of the rear bumper (sphere tracing on the
// field) to the first point closer than static_hit_m to a mapped obstacle (up to static_range_m).
// Forward motion is not limited (the laser and the avoidance cover the front).
// Fixed capacity (options.capacity, allocated at construction): observe() / rearClearance() never
// allocate. Frames: map (memory), vehicle R frame (corridor). Not thread-safe (control loop).
#include <cstdint>
#include <vector>

#include "navigation/core/grid.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/perception/tracks.hpp"

namespace bisnav {

struct BlindZoneOptions {
  bool enabled = true;
  double memory_s = 8.0;        // s, a track not seen for longer is forgotten
  double horizon_s = 2.0;       // s, constant-velocity prediction at most this far from the last sighting
  double radius = 0.3;          // m, pedestrian radius
  double spread_mps = 0.3;      // m/s, growth of the uncertainty radius with the age of the sighting
  double max_spread = 1.0;      // m, cap of that growth
  double lateral_margin = 0.2;  // m, beyond the car's half width
  double decel = 0.5;           // m/s^2, comfortable braking assumed for the cap (at most the vehicle's a_max: the runner fits it)
  double lag_s = 0.4;           // s, actuator + detection latency assumed for the cap (CyCab: 0.3 s servo + command_lag_s)
  double command_lag_s = 0.1;   // s, the part of lag_s that is not the speed servo (the runner fits lag_s to the vehicle)
  double stop_distance = 0.3;   // m, clearance kept when stopped
  // m/s, reverse speed cap while people are about (the runner: a remembered sighting, i.e. seen within
  // memory_s, last within crowd_reverse_radius_m of R; <= 0 = no cap). Nothing behind is in the front
  // laser's field, and who is behind need not have been seen at all: a car backing up 9 m onto its goal at
  // 0.7-0.9 m/s had ten people of a milling crowd within 15 m behind it, none ever tracked, while the
  // people it remembered were farther away; it caught up with one walking away at 0.5 m/s (session 16).
  // At this speed a walking person is not caught up with, and the car stops within ~0.2 m.
  double crowd_reverse_speed = 0.3;
  double crowd_reverse_radius_m = 50.0;  // m: the laser's range, i.e. anyone seen lately
  int capacity = 128;           // remembered tracks
  double static_hit_m = 0.05;   // m, field distance that counts as touching a mapped obstacle
  double static_range_m = 4.0;  // m, how far back the static march looks
  double static_stop_distance = 0.08;  // m, kept to mapped obstacles (the plans keep their safety margin)
};

// The options fitted to a vehicle, as governorFittedTo (pedestrian_governor.hpp): never more braking than
// the vehicle's a_max (decel = min(decel, a_max)), never a shorter dead time than its speed servo's lag plus
// the command path (lag_s = max(lag_s, servo_tau_s + command_lag_s)). The CyCab (a_max 0.8, servo 0.3 s)
// keeps the defaults. a_max or servo_tau_s <= 0: that part is left as it is (no servo model: CAN).
BlindZoneOptions blindZoneFittedTo(BlindZoneOptions options, double a_max, double servo_tau_s);

class BlindZoneGuard {
 public:
  // rear_x: x of the rear bumper in the R frame (< 0); half_width: m.
  BlindZoneGuard(const BlindZoneOptions& options, double rear_x, double half_width);

  // After each tracker update: remember / refresh every confirmed track (last seen = track.stamp).
  void observe(const MovingObstacleTracker& tracker, double now);
  // Negative evidence (session 5): forget every remembered sighting not refreshed by this scan whose
  // whole uncertainty disc (predicted position now, radius + spread) lies in the laser's field and was
  // seen through (every beam across the disc returns beyond it, or nothing): the pedestrian is not
  // there (a replayed pedestrian whose data ended, a track lost in the open). Sightings beside or
  // behind the car, or occluded, are kept. Call after observe() with the same scan.
  void forgetSeenFree(const LaserScan& scan, const Pose2& map_from_vehicle, const Pose2& vehicle_from_laser, double now);
  // Free distance (m) behind the rear bumper along the car's axis to the nearest remembered obstacle
  // in the corridor; kFree when none.
  double rearClearance(const Pose2& map_from_vehicle, double now) const;
  // Free distance (m) behind the rear bumper to the static map's obstacles; kFree beyond static_range_m.
  double rearStaticClearance(const Pose2& map_from_vehicle, const DistanceField& field) const;
  // v (signed front speed) capped for the clearance when v < 0; forward speeds unchanged.
  double limitReverse(double v, double clearance) const { return limitReverse(v, clearance, opt_.stop_distance); }
  double limitReverse(double v, double clearance, double stop_distance) const;
  int remembered() const { return count_; }
  // Remembered sightings whose last position is within radius (m) of the car's R point and that were not
  // seen for more than min_age_s (s) at `now`: out of the laser's view (beside or behind the car,
  // occluded); a pedestrian tracked in the field now is known not to be behind the car.
  int rememberedOutOfViewWithin(const Pose2& map_from_vehicle, double radius, double now, double min_age_s) const;
  double rearX() const { return rear_x_; }
  double halfWidth() const { return half_width_; }
  const BlindZoneOptions& options() const { return opt_; }

  static constexpr double kFree = 1e9;

  // A remembered sighting (map frame): the track's position / velocity when last matched at `seen`.
  struct Entry {
    std::uint32_t id = 0;
    Vec2 position = Vec2::Zero();
    Vec2 velocity = Vec2::Zero();
    double seen = 0.0;
  };
  // i in [0, remembered()); includes the tracks matched in the last scan (seen = their stamp).
  const Entry& entry(int i) const { return entries_[static_cast<std::size_t>(i)]; }

 private:
  BlindZoneOptions opt_;
  double rear_x_, half_width_;
  std::vector<Entry> entries_;  // capacity options.capacity
  int count_ = 0;
};

}  // namespace bisnav
