#include "drivers/sim/pedestrians_scripted.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {

double carDistance(const CarView& car, const Vec2& p) {
  if (car.footprint.size() >= 3) return std::max(0.0, pointPolygonSignedDistance(p, car.footprint));
  return (car.state.pose().translation() - p).norm();
}

ScriptedPedestrians::ScriptedPedestrians(std::vector<ScriptedPedestrianConfig> configs, int id_base) {
  agents_.reserve(configs.size());
  for (std::size_t i = 0; i < configs.size(); ++i) {
    Agent a;
    a.cfg = std::move(configs[i]);
    a.p.id = id_base + static_cast<int>(i);
    a.p.radius = a.cfg.radius;
    a.p.position = a.cfg.start;
    a.p.kind = PedestrianKind::kReplay;  // scripted: does not react to the car
    agents_.push_back(std::move(a));
  }
}

void ScriptedPedestrians::step(double t, double dt, const World& /*world*/, const CarView& car,
                               const std::vector<Pedestrian>& /*others*/) {
  if (dt <= 0.0) return;
  for (Agent& a : agents_) {
    a.p.velocity = Vec2::Zero();
    if (a.phase == ScriptPhase::kWaiting) {
      const bool time_ok = t >= a.cfg.not_before;
      const bool car_ok = a.cfg.trigger_within < 0.0 || carDistance(car, a.cfg.trigger_point) <= a.cfg.trigger_within;
      if (!time_ok || !car_ok) continue;
      a.fired_at = t;
      a.next = 0;
      a.phase = a.cfg.waypoints.empty() ? ScriptPhase::kDone : ScriptPhase::kWalking;
    }
    // Walk (possibly through several short legs and waits) for this step's dt.
    double left = dt;
    while (left > 1e-12 && a.phase != ScriptPhase::kDone) {
      if (a.phase == ScriptPhase::kStanding) {
        const double s = std::min(left, a.stand_left);
        a.stand_left -= s;
        left -= s;
        if (a.stand_left <= 1e-12) {
          ++a.next;
          a.phase = a.next < a.cfg.waypoints.size() ? ScriptPhase::kWalking : ScriptPhase::kDone;
        }
        continue;
      }
      const Vec2 target = a.cfg.waypoints[a.next].p;
      const Vec2 d = target - a.p.position;
      const double dist = d.norm();
      const double can = a.cfg.speed * left;
      if (dist <= can) {
        a.p.position = target;
        left -= dist / a.cfg.speed;
        a.phase = ScriptPhase::kStanding;
        a.stand_left = a.cfg.waypoints[a.next].wait;
      } else {
        a.p.position += d / dist * can;
        left = 0.0;
      }
    }
    if (a.phase == ScriptPhase::kWalking) {  // velocity towards the current target
      const Vec2 d = a.cfg.waypoints[a.next].p - a.p.position;
      if (d.norm() > 1e-9) a.p.velocity = d / d.norm() * a.cfg.speed;
    }
  }
}

void ScriptedPedestrians::appendActive(std::vector<Pedestrian>* out) const {
  for (const auto& a : agents_) out->push_back(a.p);
}

Status ScriptedPedestrians::validateAgainst(const std::vector<ScriptedPedestrianConfig>& configs, const World& world) {
  for (std::size_t i = 0; i < configs.size(); ++i) {
    const auto& c = configs[i];
    if (world.insideObstacle(c.start)) {
      std::ostringstream m;
      m << "scripted pedestrian " << i << ": start (" << c.start.x() << ", " << c.start.y() << ") is inside an obstacle";
      return makeError(ErrorCode::kInvalidArgument, m.str());
    }
    Vec2 from = c.start;
    for (std::size_t k = 0; k < c.waypoints.size(); ++k) {
      const Vec2 to = c.waypoints[k].p;
      if (world.insideObstacle(to) || world.segmentBlocked(from, to, c.radius)) {
        std::ostringstream m;
        m << "scripted pedestrian " << i << ": leg " << k << " (" << from.x() << ", " << from.y() << ") -> (" << to.x()
          << ", " << to.y() << ") enters or crosses a static obstacle (radius " << c.radius << " m)";
        return makeError(ErrorCode::kInvalidArgument, m.str());
      }
      from = to;
    }
  }
  return okStatus();
}

}  // namespace bisnav::sim
