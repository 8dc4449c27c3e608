#pragma once
// The simulated car: VehicleModel::step (exact kinematics, tech-notes §2.2) behind actuator
// dynamics (issue 3 §2):
//  * speed: first-order lag (speed_tau) towards the commanded v_F, clamped to [-v_reverse_max,
//    v_max], acceleration limited to a_max (VehicleLimits);
//  * steering: first-order lag (steer_tau) towards the commanded phi (clamped to phi_max), rate
//    limited to phi_rate_max;
//  * optional wheel slip: the body moves with (1 + e) v, e ~ N(0, slip_sigma) per control period,
//    while the wheels (odometry) turn with v.
// Internal sub-steps of at most 10 ms. Deterministic (own mt19937_64). Single-threaded.
#include <cstdint>
#include <memory>
#include <random>

#include "navigation/core/command.hpp"
#include "navigation/core/vehicle_state.hpp"

namespace bisnav {
class VehicleModel;
}

namespace bisnav::sim {

struct ActuatorConfig {
  double speed_tau = 0.3;   // s (0 = ideal)
  double steer_tau = 0.1;   // s (0 = ideal, rate limit still applies)
  double slip_sigma = 0.0;  // relative, per control period
};

class SimVehicle {
 public:
  SimVehicle(std::shared_ptr<const VehicleModel> model, const ActuatorConfig& cfg, const VehicleState& initial,
             std::uint64_t seed);

  // Apply cmd for dt seconds.
  void step(const Command& cmd, double dt);

  const VehicleState& state() const { return state_; }  // v = wheel speed of F (what the drive measures)
  double phiRear() const;
  double bodySpeed() const { return body_v_; }          // v_F the body really moved with (slip included)
  const VehicleModel& model() const { return *model_; }
  void reset(const VehicleState& s) { state_ = s; }

 private:
  std::shared_ptr<const VehicleModel> model_;
  ActuatorConfig cfg_;
  VehicleState state_;
  double body_v_ = 0.0;
  std::mt19937_64 rng_;
};

}  // namespace bisnav::sim
