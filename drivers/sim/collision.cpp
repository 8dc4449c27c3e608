#include "drivers/sim/collision.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {

void CollisionMonitor::update(double t, const std::vector<Vec2>& footprint, double car_speed, const World& world,
                              const std::vector<Pedestrian>& pedestrians) {
  new_events_.clear();
  const bool moving = std::abs(car_speed) > moving_speed_;
  // Static obstacles.
  thread_local std::vector<ObstacleContact> contacts;
  contacts.clear();
  const double cs = world.polygonClearance(footprint, static_search_, &contacts, 0.0);
  if (cs < static_search_) min_static_ = min_static_ < 0.0 ? cs : std::min(min_static_, cs);
  std::set<std::pair<int, int>> now;
  for (const auto& c : contacts) {
    const std::pair<int, int> key(c.cylinder ? 1 : 0, c.index);
    now.insert(key);
    if (!static_contacts_.count(key)) {
      ++static_count_;
      if (moving) ++static_fault_;
      new_events_.push_back({t, "static", c.index, moving, car_speed});
    }
  }
  static_contacts_ = std::move(now);
  // Pedestrians.
  std::set<int> pnow;
  const Vec2 c0 = footprint.front();
  for (const auto& p : pedestrians) {
    if ((p.position - c0).norm() > ped_search_ + 5.0) continue;
    const double d = polygonCircleDistance(footprint, p.position, p.radius);
    const double dc = std::max(0.0, d);
    if (dc < ped_search_) min_ped_ = min_ped_ < 0.0 ? dc : std::min(min_ped_, dc);
    if (d <= 0.0) {
      pnow.insert(p.id);
      if (!ped_contacts_.count(p.id)) {
        ++ped_count_;
        if (moving) ++ped_fault_;
        new_events_.push_back({t, "pedestrian", p.id, moving, car_speed});
      }
    }
  }
  ped_contacts_ = std::move(pnow);
  events_.insert(events_.end(), new_events_.begin(), new_events_.end());
}

}  // namespace bisnav::sim
