// SLAM evaluation helpers (see slam_metrics.hpp).
#include "navigation/slam/slam_metrics.hpp"

#include <algorithm>
#include <cmath>

#include "navigation/slam/rigid_fit.hpp"

namespace bisnav {

TrajectoryError trajectoryError(const std::vector<Pose2>& est, const std::vector<Pose2>& truth, bool align) {
  TrajectoryError e;
  const std::size_t n = std::min(est.size(), truth.size());
  e.n = n;
  if (n == 0) return e;
  if (align) {
    std::vector<Vec2> a, b;
    for (std::size_t i = 0; i < n; ++i) {
      a.push_back(est[i].translation());
      b.push_back(truth[i].translation());
    }
    e.truth_from_estimate = procrustes(a, b);
    if (n == 1) e.truth_from_estimate = Pose2{};
  }
  double ss = 0.0, hs = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Pose2 p = e.truth_from_estimate * est[i];
    const double d = (p.translation() - truth[i].translation()).norm();
    const double h = std::abs(angleDiff(p.theta, truth[i].theta));
    ss += d * d;
    hs += h * h;
    e.max_m = std::max(e.max_m, d);
    e.heading_max_rad = std::max(e.heading_max_rad, h);
  }
  e.rms_m = std::sqrt(ss / static_cast<double>(n));
  e.heading_rms_rad = std::sqrt(hs / static_cast<double>(n));
  return e;
}

double alignedRms(const std::vector<Vec2>& est, const std::vector<Vec2>& truth, bool align) {
  const std::size_t n = std::min(est.size(), truth.size());
  if (n == 0) return 0.0;
  const Pose2 T = align && n >= 2 ? procrustes(est, truth) : Pose2{};
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (T * est[i] - truth[i]).squaredNorm();
  return std::sqrt(ss / static_cast<double>(n));
}

int AssociationScorer::trueIdOf(int map_id) const {
  for (const auto& [m, t] : map_to_true_)
    if (m == map_id) return t;
  return -1;
}

void AssociationScorer::add(int true_id, int assigned_id, bool was_new) {
  const bool known = std::find(true_seen_.begin(), true_seen_.end(), true_id) != true_seen_.end();
  if (assigned_id < 0) {
    if (known) ++s_.false_neg;
  } else if (was_new) {
    if (trueIdOf(assigned_id) < 0) map_to_true_.emplace_back(assigned_id, true_id);
    if (known) ++s_.false_neg;  // a second landmark for the same true one
  } else {
    const int t = trueIdOf(assigned_id);
    if (t < 0) map_to_true_.emplace_back(assigned_id, true_id);
    if (t < 0 || t == true_id) {
      ++s_.true_pos;
    } else {
      ++s_.false_pos;
    }
  }
  if (!known && true_id >= 0) true_seen_.push_back(true_id);
}

}  // namespace bisnav
