#include "server/runtime/crowd_detour.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

namespace {

constexpr double kPathStepM = 0.5;  // spacing of the path points the corridor is tested against
constexpr int kMaxPathPoints = 160;
constexpr double kTouchM = 0.05;    // field distance that counts as touching a mapped obstacle

// Sphere tracing on the field from a to b: true when no point of the segment touches an obstacle.
bool lineFree(const DistanceField& map, const Vec2& a, const Vec2& b) {
  const Vec2 d = b - a;
  const double len = d.norm();
  if (!(len > 1e-9)) return map.at(a) > kTouchM;
  const Vec2 u = d / len;
  for (double t = 0.0;;) {
    const double clear = map.at(a + u * std::min(t, len));
    if (!(clear > kTouchM)) return false;
    if (t >= len) return true;
    t += clear;
  }
}

std::size_t sampleAt(const Trajectory& t, double tau) {
  if (t.samples.empty() || t.dt <= 0.0) return 0;
  const double last = static_cast<double>(t.samples.size() - 1);
  const double k = std::min(std::floor(std::max(0.0, tau) / t.dt + 1e-9), last);  // NaN-safe: max(0, NaN) = 0
  return static_cast<std::size_t>(k);
}

}  // namespace

int CrowdAheadMonitor::count(const Trajectory& trajectory, double tau, const BlindZoneGuard& memory, double now,
                             const DistanceField* map) const {
  if (trajectory.empty() || memory.remembered() == 0) return 0;
  std::array<Vec2, kMaxPathPoints> pts;
  int n = 0;
  const std::size_t i0 = sampleAt(trajectory, tau);
  const double s0 = trajectory.samples[i0].s;
  double next = s0 + opt_.skip_m;
  for (std::size_t i = i0; i < trajectory.samples.size() && n < kMaxPathPoints; ++i) {
    const TrajectorySample& p = trajectory.samples[i];
    if (p.s - s0 > opt_.look_ahead_m) break;
    if (p.s >= next) {
      pts[static_cast<std::size_t>(n++)] = p.y;
      next = p.s + kPathStepM;
    }
  }
  if (n == 0) return 0;
  const double w2 = opt_.corridor_half_width_m * opt_.corridor_half_width_m;
  int c = 0;
  for (int k = 0; k < memory.remembered(); ++k) {
    const BlindZoneGuard::Entry& e = memory.entry(k);
    if (now - e.seen > opt_.max_age_s) continue;
    for (int j = 0; j < n; ++j) {
      const Vec2& p = pts[static_cast<std::size_t>(j)];
      if ((p - e.position).squaredNorm() <= w2 && (map == nullptr || map->dist.empty() || lineFree(*map, p, e.position))) {
        ++c;
        break;
      }
    }
  }
  return c;
}

bool CrowdAheadMonitor::update(int count, double dt) {
  if (!opt_.enabled) return false;
  if (cooldown_s_ > 0.0) cooldown_s_ -= dt;
  held_s_ = count >= opt_.min_pedestrians ? held_s_ + dt : 0.0;
  if (cooldown_s_ > 0.0 || held_s_ < opt_.persist_s - 1e-9) return false;
  held_s_ = 0.0;
  cooldown_s_ = opt_.cooldown_s;
  return true;
}

void fillCrowd(const BlindZoneGuard& memory, double now, double max_age_s, CrowdSnapshot& out) {
  out.n = 0;
  for (int k = 0; k < memory.remembered() && out.n < CrowdSnapshot::kCapacity; ++k) {
    const BlindZoneGuard::Entry& e = memory.entry(k);
    if (now - e.seen <= max_age_s) out.positions[static_cast<std::size_t>(out.n++)] = e.position;
  }
}

void appendCrowd(const CrowdSnapshot& from, CrowdSnapshot& to) {
  for (int k = 0; k < from.n && to.n < CrowdSnapshot::kCapacity; ++k)
    to.positions[static_cast<std::size_t>(to.n++)] = from.positions[static_cast<std::size_t>(k)];
}

double remainingLength(const Trajectory& trajectory, double tau) {
  if (trajectory.empty()) return 0.0;
  return std::max(0.0, trajectory.samples.back().s - trajectory.samples[sampleAt(trajectory, tau)].s);
}

}  // namespace bisnav
