// Pedestrian speed governor (see pedestrian_governor.hpp).
#include "navigation/avoidance/pedestrian_governor.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

PedestrianGovernorOptions governorFittedTo(PedestrianGovernorOptions options, double a_max, double servo_tau_s) {
  if (a_max > 0.0) options.decel = std::min(options.decel, a_max);
  if (servo_tau_s > 0.0) options.lag_s = std::max(options.lag_s, servo_tau_s + options.sensing_lag_s);
  return options;
}

PedestrianGovernor::PedestrianGovernor(const PedestrianGovernorOptions& options, double front_x, double rear_x,
                                       double half_width)
    : opt_(options), front_x_(front_x), rear_x_(rear_x), half_width_(half_width) {
  opt_.samples = std::max(1, opt_.samples);
  opt_.iterations = std::max(1, opt_.iterations);
}

bool PedestrianGovernor::conflict(double u, double sign, const BlindZoneGuard& memory, const Pose2& vehicle_from_map,
                                  double now, const GovernorTurn (&turns)[2], int* count, int* first) const {
  const double big_t = opt_.lag_s + u / opt_.decel;
  const double c = std::cos(vehicle_from_map.theta), s = std::sin(vehicle_from_map.theta);
  bool any = false;
  for (int i = 0; i < memory.remembered(); ++i) {
    const BlindZoneGuard::Entry& e = memory.entry(i);
    const double age = std::max(0.0, now - e.seen);
    // The leading face: forward only fresh sightings (header); the sides: every sighting at most
    // side_max_age_s old (a pedestrian beside the car is out of the laser's view, and one who stood
    // there while the car stood still is still there: session 8).
    const bool face = !(sign > 0.0 && age > opt_.forward_fresh_s);
    const bool sides = age <= opt_.side_max_age_s && (turns[0].kappa != 0.0 || turns[1].kappa != 0.0);
    if (!face && !sides) continue;
    const Vec2 p = vehicle_from_map * e.position;                                   // R frame
    const Vec2 w = opt_.use_velocity ? Vec2(c * e.velocity.x() - s * e.velocity.y(), s * e.velocity.x() + c * e.velocity.y())
                                     : Vec2::Zero();
    const double rho0 = opt_.radius + opt_.margin + std::min(opt_.max_spread, opt_.spread_mps * age);
    bool hit = false;
    for (int k = 0; k <= opt_.samples && !hit; ++k) {
      const double t = big_t * k / opt_.samples;
      const double tb = std::max(0.0, t - opt_.lag_s);
      const double travel = u * std::min(t, opt_.lag_s) + u * tb - 0.5 * opt_.decel * tb * tb;
      const Vec2 q = p + w * std::min(age + t, opt_.horizon_s);
      const double rho = rho0 + 0.5 * opt_.accel * t * t;
      // Sides: the disc reaches a side band of the car (moved by its travel) that closes on it.
      const double x_rel = q.x() - sign * travel;
      if (sides && std::fabs(q.y()) <= half_width_ + rho && x_rel >= rear_x_ - rho && x_rel <= front_x_ + rho) {
        const double speed = t <= opt_.lag_s ? u : std::max(0.0, u - opt_.decel * tb);
        if (sideClosing(x_rel, rho, q.y(), speed, sign, turns) > opt_.side_closing_max) {
          hit = true;
          continue;
        }
      }
      if (!face || std::fabs(q.y()) > half_width_ + opt_.lateral_margin + rho) continue;
      // Along the direction of motion: the face at x_lead, the zone [x_lead - depth, x_lead] (forward).
      const double ahead = sign > 0.0 ? q.x() - (front_x_ + travel) : (rear_x_ - travel) - q.x();
      hit = ahead <= rho && ahead >= -opt_.face_depth - rho;
    }
    if (hit) {
      any = true;
      if (first && *first < 0) *first = i;
      if (!count) return true;
      ++*count;
    }
  }
  return any;
}

// Lateral speed (m/s) towards the pedestrian of the car's side nearest to him, for the front-wheel speed
// `speed` in direction `sign`: the fastest point of that side within the reach of his disc (centre x_rel,
// y_rel in the R frame, radius rho; the side's lateral speed is linear in x, so one of the two ends of the
// stretch x_rel +- rho on the footprint), the larger of the two turns. (Session 13: it was the point level
// with the disc's centre; a pedestrian beside the front wheels of a car turning towards him reads ~0 there,
// near the ICR, while the front corner within his reach swings at 0.15 m/s: aggressive seed 3.)
double PedestrianGovernor::sideClosing(double x_rel, double rho, double y_rel, double speed, double sign,
                                       const GovernorTurn (&turns)[2]) const {
  const double ends[2] = {std::clamp(x_rel - rho, rear_x_, front_x_), std::clamp(x_rel + rho, rear_x_, front_x_)};
  const double side = y_rel >= 0.0 ? 1.0 : -1.0;
  double worst = 0.0;
  for (const GovernorTurn& tr : turns)
    for (const double xs : ends) worst = std::max(worst, side * sign * speed * tr.kappa * (xs - tr.icr_x));
  return worst;
}

GovernorResult PedestrianGovernor::limit(double v, const BlindZoneGuard& memory, const Pose2& map_from_vehicle,
                                         double now, const GovernorTurn& turn_a, const GovernorTurn& turn_b) const {
  const GovernorTurn turns[2] = {turn_a, turn_b};
  GovernorResult r;
  r.v = v;
  r.cap = std::fabs(v);
  if (!opt_.enabled || v == 0.0 || !std::isfinite(v) || memory.remembered() == 0) return r;
  const Pose2 vehicle_from_map = map_from_vehicle.inverse();
  const double sign = v > 0.0 ? 1.0 : -1.0;
  const double u_in = std::fabs(v);
  int n = 0;
  if (!conflict(u_in, sign, memory, vehicle_from_map, now, turns, &n, &r.first)) return r;
  r.conflicts = n;
  double lo = 0.0, hi = u_in;
  if (conflict(0.0, sign, memory, vehicle_from_map, now, turns, nullptr)) {
    hi = 0.0;  // someone can reach the face within the dead time alone: stop
  } else {
    for (int it = 0; it < opt_.iterations; ++it) {
      const double mid = 0.5 * (lo + hi);
      (conflict(mid, sign, memory, vehicle_from_map, now, turns, nullptr) ? hi : lo) = mid;
    }
  }
  r.cap = lo;
  if (r.cap < opt_.stop_speed) r.cap = 0.0;
  r.v = sign * std::min(u_in, r.cap);
  r.limited = true;
  return r;
}

}  // namespace bisnav
