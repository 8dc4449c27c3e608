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
  // Trapezoidal rule over [last, s]: speed, rear steer and yaw rate are averaged over the two
  // samples that bound the interval. A zero-order hold of the earlier sample lags the steering by
  // one sample period; on a CyCab turn at 1 m/s that is a ~1 deg heading transient per turn
  // (measured on carpark_slam_mapping, docs/map-building.md), well outside the covariance below.
  auto yawRate = [&](const OdometrySample& o, double phi_r) {
    return o.vRear() * std::sin(o.phi - phi_r) / (wheelbase_ * std::cos(o.phi));
  };
  const double phi_r0 = rear_steer_ ? rear_steer_(last_.phi) : -last_.phi;
  const double phi_r1 = rear_steer_ ? rear_steer_(s.phi) : -s.phi;
  const double dth = 0.5 * (yawRate(last_, phi_r0) + yawRate(s, phi_r1)) * dt;
  const double dist = 0.5 * (last_.vRear() + s.vRear()) * dt;
  const double heading = 0.5 * (phi_r0 + phi_r1) + 0.5 * dth;  // direction of R's motion, body frame, midpoint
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
