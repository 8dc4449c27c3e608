#pragma once
// The ports that drivers implement (drivers/can, drivers/laser, drivers/sim) and the runtime uses.
//
// Contract for every port:
//  * Thread-safety: the driver's own thread (or the simulator's step) writes; the control thread
//    reads. latest*() returns a copy / an immutable snapshot and never blocks more than a short
//    internal mutex.
//  * Freshness: every sample carries the stamp of the driver's Clock; the runtime decides staleness.
//  * send() never blocks: when the transmit queue is full it returns false (a fault that the
//    runtime answers with the stop command), it never waits.
#include <memory>
#include <optional>

#include "navigation/core/command.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/odometry.hpp"

namespace bisnav {

// Feedback from the drive electronics (motor/steering controllers).
struct VehicleFeedback {
  double stamp = 0.0;
  OdometrySample odometry;
  double phi_rear = 0.0;  // rad, measured rear steering angle
  bool estop = false;     // hardware emergency stop pressed
  bool fault = false;     // drive reports a fault
};

class VehiclePort {
 public:
  virtual ~VehiclePort() = default;
  // Queue a command for the vehicle. false = queue full or link down (caller stops the car).
  virtual bool send(const Command& cmd, double stamp) = 0;
  virtual std::optional<VehicleFeedback> latestFeedback() const = 0;
};

class LaserPort {
 public:
  virtual ~LaserPort() = default;
  // The newest complete scan, or nullptr before the first one.
  virtual std::shared_ptr<const LaserScan> latestScan() const = 0;
};

}  // namespace bisnav
