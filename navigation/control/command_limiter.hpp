#pragma once
// The final command limiter: applied after the controller and the avoidance, separate from both, with
// its limits in a const table (opendbc safety-mode style; style.md "Safety patterns"). It never lets
// through: |v| above v_max / v_reverse_max, a speed INCREASE faster than a_max or with jerk above j_max,
// a speed DECREASE faster than a_brake_max or with jerk above j_brake_max (braking has its own,
// much higher jerk bound so that it is never slow), |phi| above
// phi_max, or a steering change faster than phi_rate_max. A non-finite input is a broken invariant:
// the output is the stop command (braking at a_brake_max), never an abort.
// A desired speed reachable this tick within those bounds (|dv/dt| <= a, |d2v/dt2| <= j) is passed
// through exactly; only beyond them does the limiter shape a jerk-limited approach to the target.
//
// Units: m/s, m/s^2, m/s^3, rad, rad/s; v is the speed of F. Value type, no allocation, not thread-safe.
#include <cstdint>

#include "navigation/core/command.hpp"
#include "navigation/kinematics/vehicle_params.hpp"

namespace bisnav {

struct CommandLimitTable {
  double v_max = 2.0;            // m/s forward
  double v_reverse_max = 1.0;    // m/s reverse magnitude
  double a_max = 0.8;            // m/s^2, speeding up
  double a_brake_max = 2.0;      // m/s^2, slowing down (the vehicle's service brake)
  double j_max = 2.0;            // m/s^3, speeding up
  double j_brake_max = 10.0;     // m/s^3, slowing down (reaches a_brake_max within 0.2 s)
  double phi_max = 0.35;         // rad
  double phi_rate_max = 0.6;     // rad/s
};

// CyCab-class defaults (tech-notes §1, vehicle_params.hpp defaults).
inline constexpr CommandLimitTable kCycabCommandLimits{};

// The table from a vehicle's declared limits (a_brake_max = max(2.5 a_max, 1.5 m/s^2), j_brake_max = 5 j_max).
CommandLimitTable limitTableFrom(const VehicleLimits& limits);

enum LimiterFlag : std::uint8_t {
  kLimitNone = 0,
  kLimitSpeed = 1,
  kLimitAccel = 2,
  kLimitJerk = 4,
  kLimitBrake = 8,
  kLimitSteer = 16,
  kLimitSteerRate = 32,
  kLimitInvalidInput = 64,
};

struct LimitedCommand {
  Command command;
  double accel = 0.0;        // m/s^2 of the applied speed this tick
  std::uint8_t flags = 0;    // LimiterFlag bits that were active
};

class CommandLimiter {
 public:
  explicit CommandLimiter(const CommandLimitTable& table = kCycabCommandLimits) : table_(table) {}

  // Reset the limiter's memory to the vehicle's current measured speed and steering.
  void reset(double v, double phi) { v_ = v; phi_ = phi; a_ = 0.0; have_input_ = false; }
  // Limit `desired` for a tick of dt seconds (dt <= 0 holds the previous output).
  LimitedCommand apply(const Command& desired, double dt);

  const CommandLimitTable& table() const { return table_; }
  Command last() const { return {v_, phi_}; }

 private:
  const CommandLimitTable table_;
  double v_ = 0.0, a_ = 0.0, phi_ = 0.0;
  double v_in_ = 0.0;        // the previous (bounded) input speed, for the input's own acceleration
  bool have_input_ = false;
};

}  // namespace bisnav
