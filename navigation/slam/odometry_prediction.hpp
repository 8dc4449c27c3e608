#pragma once
// Odometry prediction between scans at the control rate (paper §2.2: the control relies on
// odometry between the 140 ms laser scans). Integrates rear-wheel speed + front steering angle of a
// bi-steerable car into a motion increment of R in the vehicle frame at the previous pose, with a
// covariance that grows with distance and rotation.
//
// Kinematics (tech-notes §2.2, with the rear steer phi_r = f(phi)): R moves along theta + phi_r with
// the mean rear-wheel speed v_R; the body turns at theta' = v_R sin(phi - phi_r) / (L cos phi).
// Pure value type; not thread-safe (one owner).
#include <functional>

#include <Eigen/Core>

#include "navigation/core/odometry.hpp"
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct OdometryNoise {
  double trans_per_m = 0.02;      // m of 1-sigma translation error per m travelled
  double rot_per_m = 0.005;       // rad of heading error per m travelled
  double rot_per_rad = 0.02;      // rad of heading error per rad turned
  double floor_trans = 1e-4;      // m, per increment
  double floor_rot = 1e-5;        // rad, per increment
};

// Covariance (x, y, theta in the frame of the previous pose) of one increment.
Eigen::Matrix3d odometryCovariance(const Pose2& delta, const OdometryNoise& noise);

// Compose a pose with an increment and propagate the covariance:
// pose' = pose * delta, P' = F P F^T + G Q G^T.
void composeWithCovariance(Pose2& pose, Eigen::Matrix3d& cov, const Pose2& delta, const Eigen::Matrix3d& delta_cov);

class OdometryIntegrator {
 public:
  // wheelbase L (m); rear_steer = f(phi) (e.g. VehicleModel::rearSteer), nullptr = symmetric f = -phi.
  OdometryIntegrator(double wheelbase, std::function<double(double)> rear_steer, OdometryNoise noise = {});

  // Adds one sample (held since the previous one). The first sample only sets the time.
  void add(const OdometrySample& s);
  // The increment since the last take() (vehicle frame at the pose of that take()) and its
  // covariance; resets the accumulator.
  Pose2 take(Eigen::Matrix3d* cov = nullptr);
  // Increment accumulated since the last take(), without resetting.
  const Pose2& pending() const { return acc_; }

 private:
  double wheelbase_;
  std::function<double(double)> rear_steer_;
  OdometryNoise noise_;
  bool have_last_ = false;
  OdometrySample last_;
  Pose2 acc_;
  Eigen::Matrix3d acc_cov_ = Eigen::Matrix3d::Zero();
};

}  // namespace bisnav
