// Odometry prediction (see odometry_prediction.hpp).
#include "navigation/slam/odometry_prediction.hpp"

#include <cmath>
#include <utility>

namespace bisnav {

Eigen::Matrix3d odometryCovariance(const Pose2& d, const OdometryNoise& n) {
  const double dist = std::hypot(d.x, d.y);
  const double st = n.trans_per_m * dist + n.floor_trans;
  const double sr = n.rot_per_m * dist + n.rot_per_rad * std::abs(d.theta) + n.floor_rot;
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  Q(0, 0) = Q(1, 1) = st * st;
  Q(2, 2) = sr * sr;
  return Q;
}

void composeWithCovariance(Pose2& pose, Eigen::Matrix3d& cov, const Pose2& d, const Eigen::Matrix3d& Q) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -s * d.x - c * d.y;
  F(1, 2) = c * d.x - s * d.y;
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G << c, -s, 0, s, c, 0, 0, 0, 1;
  cov = F * cov * F.transpose() + G * Q * G.transpose();
  pose = pose * d;
}

OdometryIntegrator::OdometryIntegrator(double wheelbase, std::function<double(double)> rear_steer,
                                       OdometryNoise noise)
    : wheelbase_(wheelbase), rear_steer_(std::move(rear_steer)), noise_(noise) {}

void OdometryIntegrator::add(const OdometrySample& s) {
  if (!have_last_) {
    have_last_ = true;
    last_ = s;
    return;
  }
  const double dt = s.stamp - last_.stamp;
  if (!(dt > 0) || dt > 1.0) {  // out of order or a gap: do not integrate across it
    last_ = s;
    return;
  }
  // Hold the previous sample's speed and steering over [last, s] (zero-order hold, midpoint heading).
  const double v = last_.vRear();
  const double phi = last_.phi;
  const double phi_r = rear_steer_ ? rear_steer_(phi) : -phi;
  const double theta_dot = v * std::sin(phi - phi_r) / (wheelbase_ * std::cos(phi));
  const double dth = theta_dot * dt;
  const double dist = v * dt;
  const double heading = phi_r + 0.5 * dth;  // direction of R's motion, body frame, midpoint
  const Pose2 d{dist * std::cos(heading), dist * std::sin(heading), dth};
  composeWithCovariance(acc_, acc_cov_, d, odometryCovariance(d, noise_));
  last_ = s;
}

Pose2 OdometryIntegrator::take(Eigen::Matrix3d* cov) {
  const Pose2 d = acc_;
  if (cov) *cov = acc_cov_;
  acc_ = Pose2{};
  acc_cov_.setZero();
  return d;
}

}  // namespace bisnav
