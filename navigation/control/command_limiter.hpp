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
// Servo guard (session 6, issue 6 "after a slow-down |a| and jerk within the vehicle limits"): the
// bounds above hold for the COMMAND; the car's speed follows it through the drive's speed servo
// (first-order lag tau, acceleration saturated at the vehicle's a_max: the actuator model of
// drivers/sim/vehicle.hpp). After a stop the command may sit far below the still-braking car (the
// drive brakes at its saturation while the command fell at a_brake_max); a command ramp that starts
// there makes the REAL acceleration jump from braking to speeding up (uni_examples seed 2, t = 50.6 s:
// true jerk 2.2-2.6 m/s^3 for 0.4 s against j_max 2). With SpeedServoModel::tau_s > 0 the limiter
// predicts the car's speed (the model, pulled towards the measured speed with correction_s) and caps a
// command that would raise the predicted tick-mean acceleration a_p, in the direction of the target,
// beyond min(a_max, a_p(previous tick) + j_max dt); the
// command is then v_p + a_cap dt / (1 - exp(-dt / tau)) (the exact first-order step), never through 0.
// The cap only ever lowers |v| in the direction of motion: braking is never delayed.
//
// Brake lead (session 7, the mirror of the guard for slowing down): the command's own braking ramp
// (a_brake_max, j_brake_max) filtered by the servo made the car's TRUE deceleration reach the drive's
// 0.8 m/s^2 only 0.2-0.25 s after an avoidance stop (5 ticks: -0.07, -0.27, -0.52, -0.75, -0.8 m/s^2 from
// a cut at 1 m/s; citr_front seed 1 t = 76.45 s), while the car drove on at nearly full speed. With the
// servo model on and a target below the predicted speed v_p, the command is lowered to
//   max(target, v_p + a_lead dt / (1 - exp(-dt / tau))),  a_lead = max(a_p - 0.8 j_brake_max dt, -a_brake_max)
// (a_p: the predicted tick-mean acceleration along the motion), i.e. the drive is asked for the braking
// deceleration growing at the braking jerk bound (0.8 of it: room for the model's error) instead of the
// command's. It only ever lowers the command (never below the target, never through zero, never above
// the ramp's command, never more than a_brake_max dt below the previous output: the table's braking bound
// holds for the command with the lead too; session 8, the lead's first tick had dropped the command at
// 3.4 m/s^2 from a 1 m/s cruise): braking is never delayed. The ramp continues from the led command with its own
// acceleration memory, so a target that rises again is met by the ramp's jerk-limited turn (no jump of
// the command, no 0.8 -> 0 step of the true deceleration).
// The ramp never passes through zero against the target's direction (a ramp still braking when the
// target rose again fell to a reverse command for a forward target: 1-4 ticks per run on main).
//
// Units: m/s, m/s^2, m/s^3, rad, rad/s; v is the speed of F. Value type, no allocation, not thread-safe.
#include <cstdint>
#include <limits>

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

// The drive's speed servo as the limiter predicts it (see the servo guard above).
struct SpeedServoModel {
  double tau_s = 0.0;          // s, first-order time constant (actuator_lag.speed_s); 0 = no guard
  double correction_s = 1.0;   // s, time constant of the prediction's pull towards the measured speed
                               // (longer: less wheel-speed noise in the command, slower to absorb model error)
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
  kLimitServo = 128,       // the servo guard or the brake lead lowered the command (predicted acceleration / jerk)
};

struct LimitedCommand {
  Command command;
  double accel = 0.0;        // m/s^2 of the ramp's own acceleration this tick (without the lead's step)
  std::uint8_t flags = 0;    // LimiterFlag bits that were active
};

class CommandLimiter {
 public:
  explicit CommandLimiter(const CommandLimitTable& table = kCycabCommandLimits, const SpeedServoModel& servo = {})
      : table_(table), servo_(servo) {}

  // Reset the limiter's memory to the vehicle's current measured speed and steering.
  void reset(double v, double phi) {
    v_ = v; phi_ = phi; a_ = 0.0; have_input_ = false;
    vp_ = v; ap_ = 0.0; have_cmd_ = false;
  }
  // Limit `desired` for a tick of dt seconds (dt <= 0 holds the previous output). measured_v: the
  // vehicle's measured speed v_F at this tick (NaN = none: the servo prediction runs on the model alone).
  LimitedCommand apply(const Command& desired, double dt, double measured_v = std::numeric_limits<double>::quiet_NaN());

  const CommandLimitTable& table() const { return table_; }
  const SpeedServoModel& servo() const { return servo_; }
  Command last() const { return {v_, phi_}; }
  double predictedSpeed() const { return vp_; }   // m/s, the servo model's v_F at this tick (servo on)
  double predictedAccel() const { return ap_; }   // m/s^2, its mean over the previous tick

 private:
  // Advances the servo prediction over the previous tick and corrects it with the measurement.
  void predict(double measured_v);
  // The servo guard on this tick's command v_ (target: this tick's target speed; v_prev: the last command).
  void guard(double target, double v_prev, double dt, LimitedCommand& out);
  // The brake lead on this tick's command v_ (target: this tick's target speed; v_prev: the previous output).
  void lead(double target, double v_prev, double dt, LimitedCommand& out);

  const CommandLimitTable table_;
  const SpeedServoModel servo_;
  double v_ = 0.0, a_ = 0.0, phi_ = 0.0;
  double vp_ = 0.0, ap_ = 0.0;  // predicted speed of the car now, its mean acceleration over the last tick
  double dt_prev_ = 0.0;        // s, the period the previous command is applied for
  bool have_cmd_ = false;       // a command was issued since reset() (the prediction has something to follow)
  double v_in_ = 0.0;        // the previous (bounded) input speed, for the input's own acceleration
  bool have_input_ = false;
};

}  // namespace bisnav
