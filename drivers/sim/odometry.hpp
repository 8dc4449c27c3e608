#pragma once
// What a CyCab-class car measures (issue 3 §3): the two rear wheel speeds and the front steering
// angle, with configurable noise, per-wheel scale bias and a steering offset; plus the pose that
// the drivers' odometry integrates from them.
// Rear wheel speeds (kinematics note §2.2): v_R = v_F cos(phi) / cos f(phi); with the yaw rate
// w = v_F sin(phi - f) / (L cos f), the wheel at lateral offset +-track/2 rolls at
// v_R -+ w (track/2) cos f (left = minus), so their mean is exactly v_R.
// Measured: v_wheel_m = scale_wheel * v_wheel + N(0, wheel_speed_sigma) (exactly 0 at standstill), phi_m = phi + steer_offset + N(0, steer_sigma).
// Integration: v_F = v_R cos f(phi_m) / cos phi_m held over the period with phi_m constant (exact arc).
// Deterministic (own mt19937_64). Single-threaded.
#include <cstdint>
#include <memory>
#include <random>

#include "navigation/core/odometry.hpp"
#include "navigation/core/vehicle_state.hpp"

namespace bisnav {
class VehicleModel;
}

namespace bisnav::sim {

struct OdometryNoiseConfig {
  double wheel_speed_sigma = 0.01;  // m/s per wheel per sample
  double scale_left = 1.0;          // multiplicative bias
  double scale_right = 1.0;
  double steer_offset = 0.0;        // rad, constant bias
  double steer_sigma = 0.002;       // rad per sample
};

// The noise-free rear wheel speeds for a true state.
void rearWheelSpeeds(const VehicleModel& model, double v_front, double phi, double* left, double* right);

class SimOdometry {
 public:
  SimOdometry(std::shared_ptr<const VehicleModel> model, const OdometryNoiseConfig& cfg, std::uint64_t seed);

  // Sample at time t for the true wheel speed v_F and steering phi; integrates the pose over the
  // time since the previous sample (the previous measurement held, as a driver does).
  const OdometrySample& measure(double t, double v_front, double phi);

  const OdometrySample& last() const { return last_; }
  const OdometryPose& pose() const { return pose_; }

 private:
  std::shared_ptr<const VehicleModel> model_;
  OdometryNoiseConfig cfg_;
  std::mt19937_64 rng_;
  OdometrySample last_;
  OdometryPose pose_;
  bool first_ = true;
};

}  // namespace bisnav::sim
