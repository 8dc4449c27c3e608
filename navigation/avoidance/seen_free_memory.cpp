// Seen-free memory (see seen_free_memory.hpp).
#include "navigation/avoidance/seen_free_memory.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

namespace {
constexpr float kNever = -1e30f;
}

SeenFreeMemory::SeenFreeMemory(const SeenFreeOptions& options) : opt_(options) {
  opt_.resolution = std::max(0.05, opt_.resolution);
  n_ = std::max(4, static_cast<int>(std::ceil(2.0 * opt_.half_extent / opt_.resolution)));
  seen_.assign(static_cast<std::size_t>(n_) * static_cast<std::size_t>(n_), kNever);
}

bool SeenFreeMemory::cell(const Vec2& p, int* c, int* r) const {
  *c = static_cast<int>(std::floor((p.x() - origin_.x()) / opt_.resolution));
  *r = static_cast<int>(std::floor((p.y() - origin_.y()) / opt_.resolution));
  return *c >= 0 && *r >= 0 && *c < n_ && *r < n_;
}

void SeenFreeMemory::recentre(const Vec2& centre) {
  origin_ = centre - Vec2(opt_.half_extent, opt_.half_extent);
  std::fill(seen_.begin(), seen_.end(), kNever);
  anchored_ = true;
}

void SeenFreeMemory::observe(const LaserScan& scan, const Pose2& map_from_vehicle, const Pose2& vehicle_from_laser) {
  if (!opt_.enabled) return;
  const Vec2 car(map_from_vehicle.x, map_from_vehicle.y);
  const Vec2 rel = car - origin_;
  const double lo = opt_.recentre_m, hi = n_ * opt_.resolution - opt_.recentre_m;
  if (!anchored_ || rel.x() < lo || rel.y() < lo || rel.x() > hi || rel.y() > hi) recentre(car);
  const Pose2 map_from_laser = map_from_vehicle * vehicle_from_laser;
  const Vec2 o(map_from_laser.x, map_from_laser.y);
  const float stamp = static_cast<float>(scan.stamp);
  const double step = opt_.resolution;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float ri = scan.ranges[i];
    double end = opt_.max_range;                                          // no return: free up to max_range
    if (std::isfinite(ri) && ri < scan.range_max) end = std::min(end, static_cast<double>(ri) - opt_.hit_margin);
    if (end <= 0.0) continue;  // a return at the window (blinded) or within the margin: nothing seen free
    const double a = map_from_laser.theta + scan.angle(i);
    const Vec2 u(std::cos(a), std::sin(a));
    for (double s = 0.0; s <= end; s += step) {
      int c = 0, r = 0;
      if (!cell(o + s * u, &c, &r)) break;
      seen_[static_cast<std::size_t>(r) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(c)] = stamp;
    }
  }
}

double SeenFreeMemory::rearSeenFreeDepth(const Pose2& map_from_vehicle, double rear_x, double half_width,
                                         double now) const {
  if (!opt_.enabled) return 1e9;
  if (!anchored_) return 0.0;
  const double w = half_width + opt_.lateral_margin;
  const double step = 0.5 * opt_.resolution;
  const int ny = std::max(1, static_cast<int>(std::ceil(2.0 * w / step)));
  for (double d = 0.0; d <= opt_.max_depth; d += step) {
    for (int j = 0; j <= ny; ++j) {
      const Vec2 p = map_from_vehicle * Vec2(rear_x - d, -w + 2.0 * w * j / ny);
      int c = 0, r = 0;
      if (!cell(p, &c, &r)) return d;
      const float t = seen_[static_cast<std::size_t>(r) * static_cast<std::size_t>(n_) + static_cast<std::size_t>(c)];
      if (now - static_cast<double>(t) > opt_.max_age_s) return d;
    }
  }
  return opt_.max_depth;
}

}  // namespace bisnav
