#include "drivers/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav::sim {

SimVehicle::SimVehicle(std::shared_ptr<const VehicleModel> model, const ActuatorConfig& cfg, const VehicleState& initial,
                       std::uint64_t seed)
    : model_(std::move(model)), cfg_(cfg), state_(initial), rng_(seed) {}

double SimVehicle::phiRear() const { return model_->rearSteer(state_.phi); }

void SimVehicle::step(const Command& cmd, double dt) {
  if (!(dt > 0.0)) return;
  const auto& lim = model_->params().limits;
  const double v_target = std::clamp(std::isfinite(cmd.v) ? cmd.v : 0.0, -lim.v_reverse_max, lim.v_max);
  const double phi_target = std::clamp(std::isfinite(cmd.phi) ? cmd.phi : state_.phi, -lim.phi_max, lim.phi_max);
  double slip = 0.0;
  if (cfg_.slip_sigma > 0.0) {
    std::normal_distribution<double> n(0.0, cfg_.slip_sigma);
    slip = n(rng_);
  }
  const int n_sub = std::max(1, static_cast<int>(std::ceil(dt / 0.01 - 1e-9)));
  const double h = dt / n_sub;
  for (int k = 0; k < n_sub; ++k) {
    // Speed: lag + acceleration limit.
    double dv = cfg_.speed_tau > 0.0 ? (v_target - state_.v) * std::min(1.0, h / cfg_.speed_tau) : v_target - state_.v;
    dv = std::clamp(dv, -lim.a_max * h, lim.a_max * h);
    const double v0 = state_.v, v1 = state_.v + dv;
    // Steering: lag + rate limit.
    double phi_dot = cfg_.steer_tau > 0.0 ? (phi_target - state_.phi) / std::max(cfg_.steer_tau, h)
                                          : (phi_target - state_.phi) / h;
    phi_dot = std::clamp(phi_dot, -lim.phi_rate_max, lim.phi_rate_max);
    const double v_mid = 0.5 * (v0 + v1);
    body_v_ = v_mid * (1.0 + slip);
    VehicleState next = model_->step(state_, body_v_, phi_dot, h);
    next.v = v1;
    state_ = next;
  }
}

}  // namespace bisnav::sim
