#pragma once
// A planned, time-parameterised trajectory of the flat output H (see kinematics), sampled at the
// control period. Produced by navigation/planning, consumed by navigation/control.
// Every sample defines the car's whole state (flatness): state, reference controls and the flat
// output with its derivatives up to order 3 (needed by the flat control law, tech-notes §2.6).
#include <cstdint>
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/core/vehicle_state.hpp"

namespace bisnav {

struct TrajectorySample {
  double t = 0.0;          // s from the trajectory start
  double s = 0.0;          // m, arc length of H travelled (monotonic, counts reverse distance too)
  Vec2 y = Vec2::Zero();   // m, flat output H in the map frame
  Vec2 dy = Vec2::Zero();  // m/s
  Vec2 ddy = Vec2::Zero(); // m/s^2
  Vec2 dddy = Vec2::Zero();// m/s^3
  double tau = 0.0;        // rad, heading of the forward flat frame (theta + gamma(phi))
  double kappa = 0.0;      // 1/m, curvature of H's path w.r.t. forward body direction
  VehicleState state;      // R pose, phi, v (= reference v_F)
  double phi_dot = 0.0;    // rad/s, reference steering rate
  int direction = 1;       // +1 forward, -1 reverse
};

struct Trajectory {
  std::uint64_t id = 0;    // unique per plan (the path id the operator validates)
  double dt = 0.05;        // s, sample period
  std::vector<TrajectorySample> samples;
  double length = 0.0;     // m, path length of H
  int cusps = 0;           // direction changes

  bool empty() const { return samples.empty(); }
  double duration() const { return samples.empty() ? 0.0 : samples.back().t; }
};

}  // namespace bisnav
