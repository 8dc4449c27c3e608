#include "server/runtime/manual_driver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "navigation/kinematics/vehicle_model.hpp"
#include "server/runtime/yaml_view.hpp"

namespace bisnav {

ManualDriverConfig parseManualDriverConfig(const YamlView& b) {
  b.rejectUnknown({"type", "speed", "lookahead", "goal_tolerance", "loops", "closed", "route", "yield_to_pedestrians",
                   "yield_distance", "yield_margin"});
  ManualDriverConfig c;
  c.speed = b.number("speed", 1.0, 0.05, 10.0);
  c.lookahead = b.number("lookahead", 3.0, 0.5, 20.0);
  c.goal_tolerance = b.number("goal_tolerance", 0.5, 0.05, 10.0);
  c.loops = b.integer("loops", 1, 1, 1000);
  c.closed = b.boolean("closed", false);
  c.yield_to_pedestrians = b.boolean("yield_to_pedestrians", false);
  c.yield_distance = b.number("yield_distance", 3.0, 0.0, 50.0);
  c.yield_margin = b.number("yield_margin", 0.5, 0.0, 10.0);
  const auto pts = b.list("route");
  for (const auto& item : pts) {
    const auto seq = item.items();
    if (seq.size() != 2 && seq.size() != 3) item.fail("", "a waypoint is [x, y] or [x, y, v_limit]");
    ManualDriverConfig::Waypoint w;
    w.p = Vec2(seq[0].asNumber(), seq[1].asNumber());
    if (seq.size() == 3) {
      w.v_limit = seq[2].asNumber();
      if (!(w.v_limit > 0.0 && w.v_limit <= 10.0)) item.fail("", "waypoint speed limit must be in (0, 10] m/s");
    }
    if (!c.route.empty() && (w.p - c.route.back().p).norm() < 1e-6) item.fail("", "waypoint repeats the previous one");
    c.route.push_back(w);
  }
  if (c.route.size() < 2) b.fail("route", "needs at least 2 waypoints");
  return c;
}

ManualDriver::ManualDriver(ManualDriverConfig cfg, std::shared_ptr<const VehicleModel> model)
    : cfg_(std::move(cfg)), model_(std::move(model)) {
  for (int loop = 0; loop < cfg_.loops; ++loop) {
    for (std::size_t i = 0; i < cfg_.route.size(); ++i) {
      if (loop > 0 && i == 0 && !cfg_.closed) continue;  // open route: go back via the first point only when closed
      const auto& w = cfg_.route[i];
      if (!pts_.empty() && (w.p - pts_.back()).norm() < 1e-6) continue;
      pts_.push_back(w.p);
      v_limits_.push_back(w.v_limit);
    }
    if (cfg_.closed) {
      pts_.push_back(cfg_.route.front().p);
      v_limits_.push_back(cfg_.route.front().v_limit);
    }
  }
  cum_.assign(pts_.size(), 0.0);
  for (std::size_t i = 1; i < pts_.size(); ++i) cum_[i] = cum_[i - 1] + (pts_[i] - pts_[i - 1]).norm();
}

Vec2 ManualDriver::pointAt(double s) const {
  if (s <= 0.0) return pts_.front();
  if (s >= cum_.back()) {
    // Beyond the end: extend the last segment so that the lookahead stays ahead of the car.
    const Vec2 d = (pts_.back() - pts_[pts_.size() - 2]).normalized();
    return pts_.back() + d * (s - cum_.back());
  }
  const auto it = std::upper_bound(cum_.begin(), cum_.end(), s);
  const std::size_t i = static_cast<std::size_t>(it - cum_.begin()) - 1;
  const double seg = cum_[i + 1] - cum_[i];
  return pts_[i] + (pts_[i + 1] - pts_[i]) * ((s - cum_[i]) / seg);
}

double ManualDriver::limitAt(double s) const {
  const auto it = std::upper_bound(cum_.begin(), cum_.end(), s);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(std::max<long>(0, it - cum_.begin() - 1)),
                                              v_limits_.size() - 1);
  return v_limits_[i];
}

// Projection of p onto the route, searched in a window after s_hint (monotonic progress: the
// operator follows the route in order even where it crosses itself).
double ManualDriver::project(const Vec2& p, double s_hint) const {
  double best_s = s_hint, best_d = std::numeric_limits<double>::infinity();
  const double window = 2.0 * cfg_.lookahead + 5.0;
  for (std::size_t i = 0; i + 1 < pts_.size(); ++i) {
    if (cum_[i + 1] < s_hint - 1.0 || cum_[i] > s_hint + window) continue;
    const Vec2 a = pts_[i], d = pts_[i + 1] - pts_[i];
    const double len2 = d.squaredNorm();
    double u = len2 > 0 ? (p - a).dot(d) / len2 : 0.0;
    u = std::clamp(u, 0.0, 1.0);
    const double s = cum_[i] + u * std::sqrt(len2);
    if (s < s_hint - 1.0) continue;
    const double dist = (a + u * d - p).norm();
    if (dist < best_d) {
      best_d = dist;
      best_s = s;
    }
  }
  return std::max(best_s, s_hint);
}

void ManualDriver::observeTruth(const DriverTruth& truth) {
  truth_ = truth.state;
  have_truth_ = true;
  if (cfg_.yield_to_pedestrians) peds_ = truth.pedestrians;
}

Command ManualDriver::tick(const DriverTickInput& in) {
  if (!have_truth_ || finished_) return Command::stop(truth_.phi);
  const auto& lim = model_->params().limits;
  const FlatConfig q = model_->toFlat(truth_);
  const Vec2 h(q.x, q.y);
  s_ = project(h, s_);
  const double remaining = cum_.back() - s_;
  const double d_end = (h - pts_.back()).norm();
  max_cross_track_ = std::max(max_cross_track_, (pointAt(s_) - h).norm());
  if (remaining < cfg_.goal_tolerance && d_end < cfg_.goal_tolerance + 0.5) {
    finished_ = true;
    return Command::stop(truth_.phi);
  }
  const Vec2 target = pointAt(s_ + cfg_.lookahead);
  const Vec2 rel = target - h;
  const double alpha = angleDiff(std::atan2(rel.y(), rel.x()), q.tau);
  const double ld = std::max(rel.norm(), 0.3);
  const double kappa = 2.0 * std::sin(alpha) / ld;
  last_kappa_ = kappa;
  const double phi = model_->phiFromKappa(kappa);
  double v = std::min(cfg_.speed, lim.v_max);
  const double vl = limitAt(s_);
  if (vl > 0.0) v = std::min(v, vl);
  if (std::abs(kappa) > 1e-6) v = std::min(v, std::sqrt(lim.a_lat_max / std::abs(kappa)));
  // Slow down while the wheels are still far from the wanted angle (an operator turns then goes).
  const double steer_err = std::abs(phi - truth_.phi);
  v *= std::clamp(1.0 - steer_err / std::max(lim.phi_max, 1e-3), 0.3, 1.0);
  v = std::min(v, std::sqrt(2.0 * 0.5 * lim.a_max * std::max(0.0, remaining)) + 0.05);
  // Yield: a pedestrian inside the corridor ahead (body frame of R) stops the car.
  yielding_ = false;
  if (cfg_.yield_to_pedestrians) {
    double front = 0.0, half_w = 0.0;
    for (const auto& p : model_->params().footprint) {
      front = std::max(front, p.x());
      half_w = std::max(half_w, std::abs(p.y()));
    }
    const double reach = front + cfg_.yield_distance + truth_.v * truth_.v / (2.0 * lim.a_max);
    const Pose2 inv = truth_.pose().inverse();
    for (const auto& p : peds_) {
      const Vec2 b = inv * Vec2(p.x, p.y);
      if (b.x() > 0.0 && b.x() < reach + p.radius && std::abs(b.y()) < half_w + cfg_.yield_margin + p.radius) {
        yielding_ = true;
        break;
      }
    }
    if (yielding_) {
      yield_time_ += in.dt;
      return Command{0.0, phi};
    }
  }
  return Command{v, phi};
}

void ManualDriver::addMetrics(nlohmann::json& m) const {
  m["route_length_m"] = routeLength();
  m["route_progress_m"] = s_;
  m["reached"] = finished_;
  m["max_cross_track_m"] = max_cross_track_;
  if (cfg_.yield_to_pedestrians) m["yield_time_s"] = yield_time_;
}

void ManualDriver::addTickLog(nlohmann::json& line) const { line["route_s"] = s_; }

}  // namespace bisnav
