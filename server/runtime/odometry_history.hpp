#pragma once
// The last few odometry poses (time, pose of R in the odometry frame) and the pose at any time in
// between, so that landmarks of a laser scan can be moved from the scan's stamp to the vehicle frame
// of the current tick (issue 4 §2: observations refer to the pose of the tick that processes them).
// Used by the mapping scenario driver, the SLAM localiser of the execution scenarios and bisnavd's
// SLAM worker.
//
// Contract: push() with non-decreasing times (a sample older than the newest means time restarted,
// e.g. a new simulation or log: the history is cleared and starts again at that sample); the buffer
// keeps the newest kCapacity samples (a fixed ring, no allocation after construction). at(t)
// interpolates the relative motion linearly between the two samples that bracket t (x, y, theta
// of the increment scaled by the time fraction; exact for straight motion), and clamps to the
// oldest / newest sample outside the window. Units: s, m, rad. Not thread-safe (one owner).
#include <array>
#include <cstddef>
#include <optional>

#include "navigation/core/pose2.hpp"

namespace bisnav {

class OdometryHistory {
 public:
  // 64 samples = 3.2 s at the 20 Hz control rate: several laser periods (0.14 s).
  static constexpr std::size_t kCapacity = 64;

  void clear() { size_ = 0; }
  // Appends a sample; returns false when t is older than the newest one (the history restarts).
  bool push(double t, const Pose2& odom_from_vehicle);
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  // The pose at time t; nullopt when empty.
  std::optional<Pose2> at(double t) const;
  // The newest sample's pose, nullopt when empty.
  std::optional<Pose2> newest() const;

 private:
  struct Sample {
    double t = 0.0;
    Pose2 pose;
  };
  const Sample& sample(std::size_t k) const {  // k = 0 oldest
    return buf_[(head_ + kCapacity - size_ + k) % kCapacity];
  }
  std::array<Sample, kCapacity> buf_{};
  std::size_t head_ = 0;  // next write position
  std::size_t size_ = 0;
};

}  // namespace bisnav
