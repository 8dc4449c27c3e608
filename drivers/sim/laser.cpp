#include "drivers/sim/laser.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/sim/geometry.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {

SimLaser::SimLaser(const LaserConfig& cfg, std::uint64_t seed) : cfg_(cfg), rng_(seed) {
  const int n = std::max(1, cfg_.beams);
  const double inc = n > 1 ? cfg_.fov / (n - 1) : 0.0;
  for (int i = 0; i < n; ++i) {
    const double a = -0.5 * cfg_.fov + i * inc;
    dirs_laser_.emplace_back(std::cos(a), std::sin(a));
  }
}

double SimLaser::sweepTime() const {
  if (!cfg_.motion_distortion) return 0.0;
  return cfg_.sweep_time > 0.0 ? cfg_.sweep_time : 0.5 * cfg_.period;
}

namespace {

// Nearest pedestrian hit along a ray (candidates prefiltered) nearer than `best`, or `best`; *who = that
// pedestrian (unchanged when none is nearer).
double castPedestrians(const Vec2& o, const Vec2& d, const std::vector<const Pedestrian*>& cands, double best,
                       const Pedestrian** who = nullptr) {
  for (const Pedestrian* p : cands) {
    const double t = rayCircle(o, d, p->position, p->radius);
    if (t < best) {
      best = t;
      if (who) *who = p;
    }
  }
  return best;
}

void candidates(const Vec2& o, double range, const std::vector<Pedestrian>& peds, std::vector<const Pedestrian*>* out) {
  out->clear();
  for (const auto& p : peds)
    if ((p.position - o).norm() <= range + p.radius + 2.0) out->push_back(&p);
}

}  // namespace

void SimLaser::castExact(const Pose2& map_from_laser, const World& world, const std::vector<Pedestrian>& pedestrians,
                         std::vector<double>* ranges, std::vector<double>* reflectivity) const {
  thread_local std::vector<const Pedestrian*> cands;
  const Vec2 o = map_from_laser.translation();
  candidates(o, cfg_.range_max, pedestrians, &cands);
  const double c = std::cos(map_from_laser.theta), s = std::sin(map_from_laser.theta);
  ranges->resize(dirs_laser_.size());
  reflectivity->resize(dirs_laser_.size());
  for (std::size_t i = 0; i < dirs_laser_.size(); ++i) {
    const Vec2& dl = dirs_laser_[i];
    const Vec2 d(c * dl.x() - s * dl.y(), s * dl.x() + c * dl.y());
    const RayHit h = world.castRay(o, d, cfg_.range_max);
    const double tp = castPedestrians(o, d, cands, h.range);
    if (tp < h.range) {
      (*ranges)[i] = tp;
      (*reflectivity)[i] = cfg_.pedestrian_reflectivity;
    } else {
      (*ranges)[i] = h.hit ? h.range : cfg_.range_max;
      (*reflectivity)[i] = h.hit ? h.reflectivity : 0.0;
    }
  }
}

LaserScan SimLaser::scan(double stamp, const std::function<Pose2(double)>& map_from_vehicle_at, const World& world,
                         const std::vector<Pedestrian>& pedestrians, std::vector<int>* hit_pedestrians) {
  LaserScan out;
  if (hit_pedestrians) hit_pedestrians->clear();
  const std::size_t n = dirs_laser_.size();
  out.stamp = stamp;
  out.scan_time = sweepTime();
  out.angle_min = -0.5 * cfg_.fov;
  out.angle_increment = n > 1 ? cfg_.fov / static_cast<double>(n - 1) : 0.0;
  out.range_min = static_cast<float>(cfg_.range_min);
  out.range_max = static_cast<float>(cfg_.range_max);
  out.vehicle_from_laser = cfg_.vehicle_from_laser;
  out.ranges.resize(n);
  out.intensities.resize(n);
  std::normal_distribution<double> rn(0.0, cfg_.range_sigma), in(0.0, cfg_.intensity_sigma);
  thread_local std::vector<const Pedestrian*> cands;
  Pose2 ml = map_from_vehicle_at(stamp) * cfg_.vehicle_from_laser;
  candidates(ml.translation(), cfg_.range_max, pedestrians, &cands);
  for (std::size_t i = 0; i < n; ++i) {
    if (cfg_.motion_distortion && n > 1 && i > 0)
      ml = map_from_vehicle_at(stamp + out.scan_time * static_cast<double>(i) / static_cast<double>(n - 1)) *
           cfg_.vehicle_from_laser;
    const double c = std::cos(ml.theta), s = std::sin(ml.theta);
    const Vec2& dl = dirs_laser_[i];
    const Vec2 d(c * dl.x() - s * dl.y(), s * dl.x() + c * dl.y());
    const Vec2 o = ml.translation();
    const RayHit h = world.castRay(o, d, cfg_.range_max);
    const Pedestrian* who = nullptr;
    const double tp = castPedestrians(o, d, cands, h.range, &who);
    double r, refl;
    if (tp < h.range) {
      r = tp;
      refl = cfg_.pedestrian_reflectivity;
      if (hit_pedestrians && who && std::find(hit_pedestrians->begin(), hit_pedestrians->end(), who->id) == hit_pedestrians->end())
        hit_pedestrians->push_back(who->id);
    } else if (h.hit) {
      r = h.range;
      refl = h.reflectivity;
    } else {
      r = -1.0;
      refl = 0.0;
    }
    // Noise is drawn for every beam so the random streams stay aligned whatever is hit.
    const double nr = rn(rng_), ni = in(rng_);
    if (r < 0.0) {
      out.ranges[i] = static_cast<float>(cfg_.range_max);
      out.intensities[i] = 0.0f;
    } else {
      r = std::max(0.0, r + nr);
      out.ranges[i] = r >= cfg_.range_max ? static_cast<float>(cfg_.range_max) : static_cast<float>(r);
      out.intensities[i] = static_cast<float>(std::clamp(refl + ni, 0.0, 1.0));
    }
  }
  return out;
}

}  // namespace bisnav::sim
