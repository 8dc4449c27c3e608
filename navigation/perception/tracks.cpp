#include "navigation/perception/tracks.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

MovingObstacleTracker::MovingObstacleTracker(const TrackerOptions& o) : opt_(o), next_id_(std::max<std::uint32_t>(o.first_id, 1)) {
  opt_.max_points = std::max(opt_.max_points, 16);
  opt_.max_tracks = std::max(opt_.max_tracks, 1);
  opt_.min_cluster_points = std::max(opt_.min_cluster_points, 1);
  points_.reserve(static_cast<std::size_t>(opt_.max_points));
  centroids_.reserve(static_cast<std::size_t>(opt_.max_points));
  used_.reserve(static_cast<std::size_t>(opt_.max_points));
  tracks_.reserve(static_cast<std::size_t>(opt_.max_tracks));
  matched_.reserve(static_cast<std::size_t>(opt_.max_tracks));
}

void MovingObstacleTracker::update(const LaserScan& scan, const Pose2& map_from_vehicle) {
  // 1. End points in the vehicle frame, in beam order (clusters are contiguous runs of beams).
  points_.clear();
  centroids_.clear();
  const std::size_t cap = static_cast<std::size_t>(opt_.max_points);
  Vec2 sum = Vec2::Zero();
  Vec2 first = Vec2::Zero(), prev = Vec2::Zero();
  int n = 0;
  auto close = [&]() {
    if (n >= opt_.min_cluster_points && (prev - first).norm() <= opt_.max_cluster_width && centroids_.size() < cap)
      centroids_.push_back(map_from_vehicle * (sum / n));
    sum.setZero();
    n = 0;
  };
  for (std::size_t i = 0; i < scan.size() && points_.size() < cap; ++i) {
    if (!scan.valid(i)) {
      close();
      continue;
    }
    const Vec2 p = scan.pointInVehicle(i);
    if (n > 0 && (p - prev).norm() > opt_.cluster_gap) close();
    if (n == 0) first = p;
    sum += p;
    prev = p;
    ++n;
    points_.push_back(p);
  }
  close();
  // 2. Predict the tracks to this scan's time.
  const double dt = last_stamp_ < 0.0 ? 0.0 : std::clamp(scan.stamp - last_stamp_, 0.0, 1.0);
  last_stamp_ = scan.stamp;
  for (auto& t : tracks_) t.position += t.velocity * dt;
  // 3. Greedy nearest-neighbour association (each centroid and track used once).
  used_.assign(centroids_.size(), 0);
  matched_.assign(tracks_.size(), 0);
  for (;;) {
    double best = opt_.gate * opt_.gate;
    int bt = -1, bc = -1;
    for (std::size_t ti = 0; ti < tracks_.size(); ++ti) {
      if (matched_[ti]) continue;
      for (std::size_t ci = 0; ci < centroids_.size(); ++ci) {
        if (used_[ci]) continue;
        const double d = (centroids_[ci] - tracks_[ti].position).squaredNorm();
        if (d < best) { best = d; bt = static_cast<int>(ti); bc = static_cast<int>(ci); }
      }
    }
    if (bt < 0) break;
    auto& t = tracks_[static_cast<std::size_t>(bt)];
    const Vec2 r = centroids_[static_cast<std::size_t>(bc)] - t.position;  // innovation
    t.position += opt_.alpha * r;
    if (dt > 1e-6) t.velocity += (opt_.beta / dt) * r;
    const double sp = t.velocity.norm();
    if (sp > opt_.max_speed) t.velocity *= opt_.max_speed / sp;
    t.stamp = scan.stamp;
    ++t.hits;
    t.missed = 0;
    matched_[static_cast<std::size_t>(bt)] = 1;
    used_[static_cast<std::size_t>(bc)] = 1;
  }
  // 4. Age unmatched tracks, drop the stale ones (order-preserving compaction, no allocation).
  std::size_t w = 0;
  for (std::size_t ti = 0; ti < tracks_.size(); ++ti) {
    Track t = tracks_[ti];
    if (!matched_[ti]) ++t.missed;
    if (t.missed <= opt_.max_missed) tracks_[w++] = t;
  }
  tracks_.resize(w);
  // 5. New tracks for unused centroids.
  for (std::size_t ci = 0; ci < centroids_.size(); ++ci) {
    if (used_[ci] || tracks_.size() >= static_cast<std::size_t>(opt_.max_tracks)) continue;
    Track t;
    t.id = next_id_++;
    t.position = centroids_[ci];
    t.stamp = scan.stamp;
    t.hits = 1;
    tracks_.push_back(t);
  }
}

PredictionSummary MovingObstacleTracker::shortenSectors(SectorDistances& sectors, const SectorOptions& so,
                                                        const Pose2& map_from_vehicle,
                                                        const Pose2& vehicle_from_laser) const {
  PredictionSummary s;
  if (!opt_.predict) return s;
  const Pose2 map_from_laser = map_from_vehicle * vehicle_from_laser;
  const Pose2 laser_from_map = map_from_laser.inverse();
  const double c = std::cos(-map_from_laser.theta), sn = std::sin(-map_from_laser.theta);
  const double yaw = vehicle_from_laser.theta;
  auto shorten = [&](const Vec2& q_laser, double dist) {
    const int i = SectorDistances::sectorOf(wrapAngle(std::atan2(q_laser.y(), q_laser.x()) + yaw), so);
    if (i < 0 || i >= sectors.count) return;
    auto& d = sectors.d[static_cast<std::size_t>(i)];
    if (dist < d) {
      d = dist;
      ++s.shortened;
    }
  };
  for (const auto& t : tracks_) {
    if (!isMoving(t)) continue;
    ++s.moving_tracks;
    const Vec2 p = laser_from_map * t.position;
    const Vec2 w(c * t.velocity.x() - sn * t.velocity.y(), sn * t.velocity.x() + c * t.velocity.y());
    const double r = p.norm();
    if (r < 1e-6) continue;
    const double closing = -w.dot(p) / r;
    if (closing > 0.0) s.min_ttc_s = std::min(s.min_ttc_s, r / closing);
    // Where the pedestrian will be: the constant-velocity path over [0, horizon_s], sampled, plus its
    // closest approach to the laser; each point shortens the sector it lies in to its range.
    const int n = std::max(1, opt_.prediction_samples);
    for (int k = 1; k <= n; ++k) {
      const Vec2 q = p + w * (opt_.horizon_s * k / n);
      shorten(q, std::max(opt_.min_distance, q.norm()));
    }
    const double w2 = w.squaredNorm();
    if (w2 > 1e-12) {
      const double t_star = std::clamp(-w.dot(p) / w2, 0.0, opt_.horizon_s);
      const Vec2 q = p + w * t_star;
      // Heading (almost) straight at the laser: the closest point is at the laser itself and has no
      // bearing of its own; it is on the pedestrian's current bearing.
      shorten(q.norm() > opt_.min_distance ? q : p, std::max(opt_.min_distance, q.norm()));
    }
  }
  return s;
}

}  // namespace bisnav
