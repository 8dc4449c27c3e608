#include "navigation/avoidance/blind_zone_guard.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

BlindZoneOptions blindZoneFittedTo(BlindZoneOptions options, double a_max, double servo_tau_s) {
  if (a_max > 0.0) options.decel = std::min(options.decel, a_max);
  if (servo_tau_s > 0.0) options.lag_s = std::max(options.lag_s, servo_tau_s + options.command_lag_s);
  return options;
}

BlindZoneGuard::BlindZoneGuard(const BlindZoneOptions& options, double rear_x, double half_width)
    : opt_(options), rear_x_(rear_x), half_width_(half_width) {
  entries_.resize(static_cast<std::size_t>(std::max(1, opt_.capacity)));
}

void BlindZoneGuard::observe(const MovingObstacleTracker& tracker, double now) {
  // Forget old sightings (compaction keeps the order; no allocation).
  int w = 0;
  for (int i = 0; i < count_; ++i) {
    const Entry& e = entries_[static_cast<std::size_t>(i)];
    if (now - e.seen <= opt_.memory_s) entries_[static_cast<std::size_t>(w++)] = e;
  }
  count_ = w;
  for (int k = 0; k < tracker.trackCount(); ++k) {
    const Track& t = tracker.track(k);
    if (!tracker.isConfirmed(t) || t.missed > 0) continue;  // refreshed only when matched in this scan
    int slot = -1;
    for (int i = 0; i < count_; ++i)
      if (entries_[static_cast<std::size_t>(i)].id == t.id) slot = i;
    if (slot < 0) {
      if (count_ < static_cast<int>(entries_.size())) {
        slot = count_++;
      } else {  // full: replace the oldest sighting
        slot = 0;
        for (int i = 1; i < count_; ++i)
          if (entries_[static_cast<std::size_t>(i)].seen < entries_[static_cast<std::size_t>(slot)].seen) slot = i;
      }
    }
    entries_[static_cast<std::size_t>(slot)] = {t.id, t.position, t.velocity, t.stamp};
  }
}

void BlindZoneGuard::forgetSeenFree(const LaserScan& scan, const Pose2& map_from_vehicle,
                                    const Pose2& vehicle_from_laser, double now) {
  if (!opt_.enabled || scan.size() < 2 || !(scan.angle_increment > 0.0)) return;
  const Pose2 laser_from_map = (map_from_vehicle * vehicle_from_laser).inverse();
  const double a_max = scan.angle(scan.size() - 1);
  int w = 0;
  for (int i = 0; i < count_; ++i) {
    const Entry& e = entries_[static_cast<std::size_t>(i)];
    bool seen_free = false;
    if (e.seen < scan.stamp - 1e-6) {
      const double age = std::max(0.0, now - e.seen);
      const Vec2 q = laser_from_map * (e.position + e.velocity * std::min(age, opt_.horizon_s));
      const double rho = opt_.radius + std::min(opt_.max_spread, opt_.spread_mps * age);
      const double r = q.norm();
      if (r > rho + 0.1 && r + rho < static_cast<double>(scan.range_max)) {
        const double b = std::atan2(q.y(), q.x()), half = std::asin(std::min(1.0, rho / r));
        if (b - half >= scan.angle_min && b + half <= a_max) {
          const auto i0 = static_cast<std::size_t>(std::floor((b - half - scan.angle_min) / scan.angle_increment));
          const auto i1 = std::min(scan.size() - 1,
                                   static_cast<std::size_t>(std::ceil((b + half - scan.angle_min) / scan.angle_increment)));
          seen_free = true;
          for (std::size_t k = i0; k <= i1 && seen_free; ++k) {
            const float rk = scan.ranges[k];
            // No return at all (NaN / beyond range_max) = free; a return nearer than the disc's far side = maybe it.
            if (std::isfinite(rk) && rk < scan.range_max && static_cast<double>(rk) < r + rho) seen_free = false;
          }
        }
      }
    }
    if (!seen_free) entries_[static_cast<std::size_t>(w++)] = e;
  }
  count_ = w;
}

int BlindZoneGuard::rememberedOutOfViewWithin(const Pose2& map_from_vehicle, double radius, double now,
                                              double min_age_s) const {
  const Vec2 car(map_from_vehicle.x, map_from_vehicle.y);
  int n = 0;
  for (int i = 0; i < count_; ++i) {
    const Entry& e = entries_[static_cast<std::size_t>(i)];
    if (now - e.seen > min_age_s && (e.position - car).norm() <= radius) ++n;
  }
  return n;
}

double BlindZoneGuard::rearClearance(const Pose2& map_from_vehicle, double now) const {
  if (!opt_.enabled) return kFree;
  const Pose2 vehicle_from_map = map_from_vehicle.inverse();
  double best = kFree;
  for (int i = 0; i < count_; ++i) {
    const Entry& e = entries_[static_cast<std::size_t>(i)];
    const double age = std::max(0.0, now - e.seen);
    const Vec2 q_map = e.position + e.velocity * std::min(age, opt_.horizon_s);
    const double rho = opt_.radius + std::min(opt_.max_spread, opt_.spread_mps * age);
    const Vec2 q = vehicle_from_map * q_map;
    if (q.x() - rho > rear_x_) continue;                                  // not behind the rear bumper
    if (std::fabs(q.y()) > half_width_ + opt_.lateral_margin + rho) continue;  // outside the corridor
    best = std::min(best, std::max(0.0, rear_x_ - q.x() - rho));
  }
  return best;
}

double BlindZoneGuard::rearStaticClearance(const Pose2& map_from_vehicle, const DistanceField& field) const {
  if (!opt_.enabled) return kFree;
  double best = kFree;
  const Vec2 back = map_from_vehicle * Vec2(-1.0, 0.0) - map_from_vehicle * Vec2(0.0, 0.0);  // unit, map frame
  for (int j = 0; j < 5; ++j) {
    const double y = -half_width_ + 0.5 * half_width_ * j;
    const Vec2 p0 = map_from_vehicle * Vec2(rear_x_, y);
    double s = 0.0;
    for (int it = 0; it < 200 && s <= opt_.static_range_m; ++it) {
      const double d = field.at(p0 + s * back);
      if (d < opt_.static_hit_m) {
        best = std::min(best, s);
        break;
      }
      s += std::max(d - 0.5 * opt_.static_hit_m, 0.02);
    }
  }
  return best;
}

double BlindZoneGuard::limitReverse(double v, double clearance, double stop_distance) const {
  if (!opt_.enabled || v >= 0.0 || clearance >= kFree) return v;
  const double room = clearance - stop_distance;
  if (room <= 0.0) return 0.0;
  // v^2 / (2 a) + v tau = room  ->  v = a (-tau + sqrt(tau^2 + 2 room / a)).
  const double a = opt_.decel, tau = opt_.lag_s;
  const double cap = a * (-tau + std::sqrt(tau * tau + 2.0 * room / a));
  return std::max(v, -cap);
}

}  // namespace bisnav
