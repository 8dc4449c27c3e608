#include "drivers/sim/social_force.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {

namespace {
constexpr double kGoalReachedM = 0.5;  // an agent this near its goal has arrived (and is not held)
}  // namespace

SocialForceCrowd::SocialForceCrowd(const SocialForceConfig& cfg, const World& world, std::uint64_t seed)
    : cfg_(cfg), rng_(seed) {
  std::normal_distribution<double> speed(cfg_.speed, cfg_.speed_sigma);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  for (int i = 0; i < cfg_.count; ++i) {
    Agent a;
    a.p.id = cfg_.id_base + i;
    a.p.radius = cfg_.radius;
    a.p.position = freePoint(world);
    a.v0 = std::clamp(speed(rng_), 0.3, 2.5);
    a.aggressive = u01(rng_) < cfg_.aggressive_fraction;
    a.p.kind = a.aggressive ? PedestrianKind::kAggressive : PedestrianKind::kSocial;
    newGoal(a, world, nullptr);
    agents_.push_back(a);
  }
}

Vec2 SocialForceCrowd::freePoint(const World& world) {
  std::uniform_real_distribution<double> ux(cfg_.region_min.x(), cfg_.region_max.x());
  std::uniform_real_distribution<double> uy(cfg_.region_min.y(), cfg_.region_max.y());
  Vec2 q = Vec2::Zero();
  for (int tries = 0; tries < 200; ++tries) {
    const Vec2 p(ux(rng_), uy(rng_));
    q = p;
    if (world.insideObstacle(p)) continue;
    Vec2 n;
    if (world.nearestObstaclePoint(p, cfg_.radius + 0.2, &n)) continue;
    return p;
  }
  return q;  // region almost full: accept the last draw (constructor validity is the config's job)
}

void SocialForceCrowd::newGoal(Agent& a, const World& world, const CarView* car, const Vec2* away_from) {
  const bool was_crossing = a.crossing;
  a.crossing = false;
  if (a.aggressive && car != nullptr && !was_crossing &&
      (car->state.pose().translation() - a.p.position).norm() < cfg_.cross_trigger) {
    // Cross the car's path: a point ahead of the car, on the side opposite to the agent.
    const Pose2 pose = car->state.pose();
    const Vec2 fwd = pose.heading();
    const Vec2 left(-fwd.y(), fwd.x());
    const double side = (a.p.position - pose.translation()).dot(left) >= 0.0 ? -1.0 : 1.0;
    std::uniform_real_distribution<double> u(3.0, 6.0);
    const Vec2 g = pose.translation() + fwd * cfg_.cross_ahead + left * (side * u(rng_));
    if (!world.insideObstacle(g) && !world.segmentBlocked(a.p.position, g, cfg_.radius)) {
      a.goal = g;
      a.crossing = true;
      return;
    }
  }
  // An ordinary goal: a free point in straight-line view (agents do not plan around walls); after giving
  // a goal up, one that does not lie in the direction that held the agent, if one is found.
  Vec2 visible = Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  for (int tries = 0; tries < 40; ++tries) {
    const Vec2 g = freePoint(world);
    if (world.segmentBlocked(a.p.position, g, cfg_.radius)) continue;
    if (away_from == nullptr || (g - a.p.position).dot(*away_from) <= 0.0) {
      a.goal = g;
      return;
    }
    visible = g;
  }
  a.goal = std::isfinite(visible.x()) ? visible : freePoint(world);
}

void SocialForceCrowd::step(double /*t*/, double dt, const World& world, const CarView& car,
                            const std::vector<Pedestrian>& others) {
  if (dt <= 0.0) return;
  thread_local std::vector<Vec2> wall_pts;
  const double range = cfg_.interaction_range;
  std::vector<Vec2> acc(agents_.size(), Vec2::Zero());
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    const Vec2 to_goal = a.goal - a.p.position;
    const double dg = to_goal.norm();
    if (dg < kGoalReachedM) {
      newGoal(a, world, &car);
    }
    const Vec2 e = dg > 1e-9 ? Vec2(to_goal / dg) : Vec2::Zero();
    Vec2 f = (a.v0 * e - a.p.velocity) / cfg_.tau;
    // Other agents of this crowd.
    for (std::size_t j = 0; j < agents_.size(); ++j) {
      if (j == i) continue;
      const Vec2 d = a.p.position - agents_[j].p.position;
      const double dn = d.norm();
      if (dn > range || dn < 1e-9) continue;
      f += cfg_.a_ped * std::exp((a.p.radius + agents_[j].p.radius - dn) / cfg_.b_ped) * (d / dn);
    }
    // Pedestrians of other sources (replays).
    for (const auto& o : others) {
      const Vec2 d = a.p.position - o.position;
      const double dn = d.norm();
      if (dn > range || dn < 1e-9) continue;
      f += cfg_.a_ped * std::exp((a.p.radius + o.radius - dn) / cfg_.b_ped) * (d / dn);
    }
    // Static obstacles.
    world.nearbyObstaclePoints(a.p.position, range, &wall_pts);
    for (const auto& w : wall_pts) {
      const Vec2 d = a.p.position - w;
      const double dn = d.norm();
      if (dn < 1e-9) continue;
      f += cfg_.a_wall * std::exp((a.p.radius - dn) / cfg_.b_wall) * (d / dn);
    }
    // The car (ignored by aggressive agents).
    if (!a.aggressive && car.footprint.size() >= 3) {
      const Vec2 nearest = nearestOnPolygon(a.p.position, car.footprint);
      const double best = (nearest - a.p.position).norm();
      if (best < range && best > 1e-9) {
        const Vec2 d = (a.p.position - nearest) / best;
        f += cfg_.a_car * std::exp((a.p.radius - best) / cfg_.b_car) * d;
      }
    }
    acc[i] = f;
  }
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    Agent& a = agents_[i];
    Vec2 v = a.p.velocity + acc[i] * dt;
    const double vmax = 1.3 * a.v0;
    if (v.norm() > vmax) v *= vmax / v.norm();
    Vec2 next = a.p.position + v * dt;
    if (world.segmentBlocked(a.p.position, next) || world.insideObstacle(next)) {
      ++refused_;
      a.p.velocity = Vec2::Zero();
      newGoal(a, world, &car);
      continue;
    }
    // The car's body (header): a step deeper into it is not taken as it is. The agent slides along the
    // body (the step's component into the car's nearest edge is dropped), as a person brushing past a
    // parked car does; if that step too goes deeper (a corner), the agent stands and its patience below
    // sends it elsewhere if the car stays in its way. Stepping out of it is always allowed (the car may
    // have moved onto the agent).
    if (car.footprint.size() >= 3) {
      const double d_now = polygonCircleDistance(car.footprint, a.p.position, a.p.radius);
      const auto deeper = [&](const Vec2& q) { return polygonCircleDistance(car.footprint, q, a.p.radius) < std::min(0.0, d_now); };
      if (deeper(next)) {
        ++car_refused_;
        const Vec2 to_edge = nearestOnPolygon(a.p.position, car.footprint) - a.p.position;
        const Vec2 into = pointInPolygon(a.p.position, car.footprint) ? Vec2(-to_edge) : to_edge;
        const double n = into.norm();
        const Vec2 slide = n > 1e-9 ? Vec2(v - std::max(0.0, v.dot(into / n)) * (into / n)) : Vec2::Zero();
        const Vec2 slid = a.p.position + slide * dt;
        if (deeper(slid)) {
          v = Vec2::Zero();
          next = a.p.position;
        } else {
          ++car_slid_;
          v = slide;
          next = slid;
        }
      }
    }
    a.p.position = next;
    a.p.velocity = v;
    // Patience (header): held with the goal still ahead -> give the goal up.
    if (cfg_.stuck_s > 0.0 && v.norm() < cfg_.stuck_speed && (a.goal - a.p.position).norm() > kGoalReachedM) {
      a.held_s += dt;
      if (a.held_s > cfg_.stuck_s) {
        a.held_s = 0.0;
        ++give_ups_;
        const Vec2 held_towards = a.goal - a.p.position;
        newGoal(a, world, nullptr, &held_towards);
      }
    } else {
      a.held_s = 0.0;
    }
  }
}

void SocialForceCrowd::appendActive(std::vector<Pedestrian>* out) const {
  for (const auto& a : agents_) out->push_back(a.p);
}

}  // namespace bisnav::sim
