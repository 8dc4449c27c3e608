// Odometry pose history (see odometry_history.hpp).
#include "server/runtime/odometry_history.hpp"

namespace bisnav {

bool OdometryHistory::push(double t, const Pose2& odom_from_vehicle) {
  const bool in_order = size_ == 0 || t >= sample(size_ - 1).t;
  if (!in_order) size_ = 0;
  buf_[head_] = Sample{t, odom_from_vehicle};
  head_ = (head_ + 1) % kCapacity;
  if (size_ < kCapacity) ++size_;
  return in_order;
}

std::optional<Pose2> OdometryHistory::newest() const {
  if (size_ == 0) return std::nullopt;
  return sample(size_ - 1).pose;
}

std::optional<Pose2> OdometryHistory::at(double t) const {
  if (size_ == 0) return std::nullopt;
  if (t >= sample(size_ - 1).t) return sample(size_ - 1).pose;
  if (t <= sample(0).t) return sample(0).pose;
  // Scans are recent: search from the newest sample backwards.
  for (std::size_t k = size_ - 1; k > 0; --k) {
    const Sample& s0 = sample(k - 1);
    if (s0.t > t) continue;
    const Sample& s1 = sample(k);
    const double a = s1.t > s0.t ? (t - s0.t) / (s1.t - s0.t) : 1.0;
    const Pose2 rel = s0.pose.inverse() * s1.pose;
    return s0.pose * Pose2{a * rel.x, a * rel.y, a * rel.theta};
  }
  return sample(0).pose;
}

}  // namespace bisnav
