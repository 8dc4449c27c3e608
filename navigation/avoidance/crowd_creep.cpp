// Crowd creep (see crowd_creep.hpp).
#include "navigation/avoidance/crowd_creep.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bisnav {

CrowdCreep::CrowdCreep(const CreepOptions& options, double rear_x, double front_x, double half_width)
    : opt_(options), rear_x_(rear_x), front_x_(front_x), half_width_(half_width) {
  opt_.step_m = std::max(0.005, opt_.step_m);
}

int CrowdCreep::peopleNear(const BlindZoneGuard& memory, const Pose2& map_from_vehicle, double now) const {
  const Vec2 car(map_from_vehicle.x, map_from_vehicle.y);
  int n = 0;
  for (int i = 0; i < memory.remembered(); ++i) {
    const BlindZoneGuard::Entry& e = memory.entry(i);
    if (now - e.seen <= opt_.people_fresh_s && (e.position - car).norm() <= opt_.people_radius) ++n;
  }
  return n;
}

double CrowdCreep::sideSwingSpeedCap(double kappa, double icr_x) const {
  // Lateral speed of a footprint point at x: u |kappa| |x - icr_x|, largest at a bumper.
  const double lever = std::abs(kappa) * std::max(std::abs(rear_x_ - icr_x), std::abs(front_x_ - icr_x));
  if (!(lever > 0.0) || !std::isfinite(lever)) return std::numeric_limits<double>::infinity();
  return std::max(0.0, opt_.side_closing_max) / lever;
}

bool CrowdCreep::inside(const Vec2& p) const {
  const double m = opt_.lateral_margin;
  return p.x() >= rear_x_ - m && p.x() <= front_x_ + m && std::fabs(p.y()) <= half_width_ + m;
}

double CrowdCreep::sweptFree(const std::vector<Vec2>& points, int count, bool straight, const Vec2& icr,
                             double max_len) const {
  count = std::min(count, static_cast<int>(points.size()));
  if (max_len <= 0.0) return 0.0;
  // The footprint moves forward by s (front-bumper arc length); a point p is inside the moved footprint
  // when the inverse motion brings it inside the footprint at rest. Straight: p - (s, 0). Turning: p
  // rotated by -s / r_front about the centre (r_front = distance of the front bumper's centre to it).
  double r_front = 1.0, r_far = 1.0, sign = 1.0;
  if (!straight) {
    r_front = std::hypot(front_x_ - icr.x(), icr.y());
    const double m = opt_.lateral_margin;
    for (const double x : {rear_x_ - m, front_x_ + m})
      for (const double y : {-half_width_ - m, half_width_ + m}) r_far = std::max(r_far, std::hypot(x - icr.x(), y - icr.y()));
    // Forward motion turns left (counter-clockwise) when the centre is on the left (y > 0).
    sign = icr.y() > 0.0 ? 1.0 : -1.0;
    if (!(r_front > 1e-6) || !std::isfinite(r_front)) straight = true;
  }
  // Step so that no point of the grown footprint moves more than step_m between samples.
  const double step = straight ? opt_.step_m : opt_.step_m * r_front / std::max(r_front, r_far);
  const int n = static_cast<int>(std::ceil(max_len / step));
  for (int k = 0; k <= n; ++k) {
    const double s = std::min(max_len, k * step);
    const double a = straight ? 0.0 : -sign * s / r_front;
    const double c = std::cos(a), sn = std::sin(a);
    for (int i = 0; i < count; ++i) {
      const Vec2& p = points[static_cast<std::size_t>(i)];
      Vec2 q;
      if (straight) {
        q = Vec2(p.x() - s, p.y());
      } else {
        const Vec2 d = p - icr;
        q = icr + Vec2(c * d.x() - sn * d.y(), sn * d.x() + c * d.y());
      }
      if (inside(q)) return std::max(0.0, s - step);
    }
  }
  return max_len;
}

}  // namespace bisnav
