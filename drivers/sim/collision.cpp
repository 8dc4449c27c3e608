#include "drivers/sim/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {

ContactGeometry contactGeometry(const std::vector<Vec2>& footprint, const Vec2& centre) {
  ContactGeometry g;
  const std::size_t n = footprint.size();
  if (n == 0) return g;
  double best = std::numeric_limits<double>::infinity();
  std::size_t edge = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = footprint[i];
    const Vec2& b = footprint[(i + 1) % n];
    const Vec2 q = closestOnSegment(centre, a, b);
    const double d = (centre - q).squaredNorm();
    if (d < best) {
      best = d;
      g.point = q;
      edge = i;
    }
  }
  if (!pointInPolygon(centre, footprint) && best > 1e-18) {
    g.normal = (centre - g.point) / std::sqrt(best);
    return g;
  }
  // Centre inside (or on) the footprint: the outward normal of the nearest edge.
  double area2 = 0.0;  // > 0 = counter-clockwise
  for (std::size_t i = 0; i < n; ++i) area2 += cross2(footprint[i], footprint[(i + 1) % n]);
  const Vec2 e = footprint[(edge + 1) % n] - footprint[edge];
  Vec2 out = area2 >= 0.0 ? Vec2(e.y(), -e.x()) : Vec2(-e.y(), e.x());
  const double len = out.norm();
  g.normal = len > 0.0 ? Vec2(out / len) : Vec2::Zero();
  return g;
}

Vec2 footprintPointVelocity(const std::vector<Vec2>& previous, const std::vector<Vec2>& current, const Vec2& q,
                            double dt) {
  if (previous.size() != current.size() || current.size() < 2 || !(dt > 0.0)) return Vec2::Zero();
  Vec2 c_prev = Vec2::Zero(), c_now = Vec2::Zero();
  for (std::size_t i = 0; i < current.size(); ++i) {
    c_prev += previous[i];
    c_now += current[i];
  }
  c_prev /= static_cast<double>(previous.size());
  c_now /= static_cast<double>(current.size());
  const Vec2 ep = previous[1] - previous[0];
  const Vec2 en = current[1] - current[0];
  const double dth = std::atan2(cross2(ep, en), ep.dot(en));  // rotation previous -> current
  const double c = std::cos(dth), s = std::sin(dth);
  const Vec2 r = q - c_now;
  const Vec2 q_prev = c_prev + Vec2(c * r.x() + s * r.y(), -s * r.x() + c * r.y());  // R(-dth) r
  return (q - q_prev) / dt;
}

void CollisionMonitor::update(double t, const std::vector<Vec2>& footprint, double car_speed, const World& world,
                              const std::vector<Pedestrian>& pedestrians) {
  new_events_.clear();
  const bool moving = std::abs(car_speed) > moving_speed_;
  const bool have_prev = prev_footprint_.size() == footprint.size() && t > prev_t_;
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
      CollisionEvent ev;
      ev.t = t;
      ev.what = "static";
      ev.id = c.index;
      ev.at_fault = moving;
      ev.car_speed = car_speed;
      ev.while_moving = moving;
      new_events_.push_back(ev);
    }
  }
  static_contacts_ = std::move(now);
  // Pedestrians.
  std::set<int> pnow;
  const Vec2 c0 = footprint.front();
  for (const auto& p : pedestrians) {
    {
      auto it = seen_.find(p.id);
      bool appears = false;
      if (it == seen_.end()) {
        it = seen_.emplace(p.id, Seen{t, t, p.position}).first;
        appears = true;
      } else {
        // Gone for a while, or a jump no walker makes (a replay restarting its track): a new appearance.
        if (t - it->second.last_t > 0.25 || (p.position - it->second.last).norm() > 0.5) {
          it->second.appeared = t;
          appears = true;
        }
        it->second.last_t = t;
        it->second.last = p.position;
      }
      if (appears) {
        it->second.observed = -1.0;
        it->second.appeared_distance = std::max(0.0, polygonCircleDistance(footprint, p.position, p.radius));
        it->second.appeared_speed = std::abs(car_speed);
      }
    }
    if ((p.position - c0).norm() > ped_search_ + 5.0) continue;
    const double d = polygonCircleDistance(footprint, p.position, p.radius);
    const double dc = std::max(0.0, d);
    if (dc < ped_search_) min_ped_ = min_ped_ < 0.0 ? dc : std::min(min_ped_, dc);
    if (d <= 0.0) {
      pnow.insert(p.id);
      if (!ped_contacts_.count(p.id)) {
        CollisionEvent ev;
        ev.t = t;
        ev.what = "pedestrian";
        ev.id = p.id;
        ev.car_speed = car_speed;
        ev.while_moving = moving;
        const ContactGeometry g = contactGeometry(footprint, p.position);
        ev.contact_point = g.point;
        ev.normal = g.normal;
        ev.car_closing_speed = have_prev
                                   ? footprintPointVelocity(prev_footprint_, footprint, g.point, t - prev_t_).dot(g.normal)
                                   : std::abs(car_speed);
        ev.pedestrian_closing_speed = -p.velocity.dot(g.normal);
        ev.at_fault = ev.car_closing_speed > closing_speed_;
        const Seen& sn = seen_[p.id];
        ev.pedestrian_present_s = t - sn.appeared;
        ev.appeared_distance_m = sn.appeared_distance;
        ev.appeared_car_speed = sn.appeared_speed;
        ev.observed_before_s = sn.observed >= 0.0 ? t - sn.observed : -1.0;
        if (ev.at_fault && sn.observed < 0.0) ++ped_fault_unseen_;
        if (stopping_decel_ > 0.0) {
          const double va = sn.appeared_speed;
          ev.within_stopping = sn.appeared_distance <= va * va / (2.0 * stopping_decel_) &&
                               ev.pedestrian_present_s < va / stopping_decel_;
        }
        if (ev.at_fault && ev.pedestrian_present_s < fresh_s_) ++ped_fault_fresh_;
        if (ev.at_fault && ev.within_stopping) ++ped_fault_stopping_;
        ++ped_count_;
        if (moving) ++ped_moving_;
        if (ev.at_fault) ++ped_fault_;
        new_events_.push_back(ev);
      }
    }
  }
  ped_contacts_ = std::move(pnow);
  events_.insert(events_.end(), new_events_.begin(), new_events_.end());
  prev_footprint_ = footprint;
  prev_t_ = t;
}

void CollisionMonitor::markObserved(const std::vector<int>& ids, double t) {
  for (const int id : ids) {
    const auto it = seen_.find(id);
    if (it != seen_.end()) it->second.observed = std::max(it->second.observed, t);
  }
}

}  // namespace bisnav::sim
