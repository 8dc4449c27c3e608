#include "drivers/sim/odometry.hpp"

#include <cmath>

#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav::sim {

void rearWheelSpeeds(const VehicleModel& model, double v_front, double phi, double* left, double* right) {
  const double f = model.rearSteer(phi);
  const double L = model.wheelbase();
  const double v_rear = v_front * std::cos(phi) / std::cos(f);
  const double w = v_front * std::sin(phi - f) / (L * std::cos(f));
  const double half = 0.5 * model.params().track_width;
  *left = v_rear - w * half * std::cos(f);
  *right = v_rear + w * half * std::cos(f);
}

SimOdometry::SimOdometry(std::shared_ptr<const VehicleModel> model, const OdometryNoiseConfig& cfg, std::uint64_t seed)
    : model_(std::move(model)), cfg_(cfg), rng_(seed) {}

const OdometrySample& SimOdometry::measure(double t, double v_front, double phi) {
  // Integrate the previous measurement over [last.stamp, t].
  if (!first_ && t > last_.stamp) {
    const double dt = t - last_.stamp;
    const double phi_m = last_.phi;
    const double f = model_->rearSteer(phi_m);
    const double v_f = last_.vRear() * std::cos(f) / std::cos(phi_m);
    VehicleState s;
    s.x = pose_.odom_from_vehicle.x;
    s.y = pose_.odom_from_vehicle.y;
    s.theta = pose_.odom_from_vehicle.theta;
    s.phi = phi_m;
    const VehicleState n = model_->step(s, v_f, 0.0, dt);
    pose_.odom_from_vehicle = Pose2{n.x, n.y, n.theta};
    pose_.distance += std::abs(last_.vRear()) * dt;
  }
  double l, r;
  rearWheelSpeeds(*model_, v_front, phi, &l, &r);
  std::normal_distribution<double> nw(0.0, cfg_.wheel_speed_sigma), ns(0.0, cfg_.steer_sigma);
  double e_l = nw(rng_), e_r = nw(rng_);
  const double e_s = ns(rng_);
  if (std::abs(v_front) < 1e-3) e_l = e_r = 0.0;  // encoders read 0 at standstill
  last_.stamp = t;
  last_.v_rear_left = cfg_.scale_left * l + e_l;
  last_.v_rear_right = cfg_.scale_right * r + e_r;
  last_.phi = phi + cfg_.steer_offset + e_s;
  pose_.stamp = t;
  first_ = false;
  return last_;
}

}  // namespace bisnav::sim
