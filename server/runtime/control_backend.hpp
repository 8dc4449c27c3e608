#pragma once
// The vehicle and laser backends of bisnavd's control thread (config/bisnavd.yaml
// `backend: {vehicle: sim|can, laser: sim|sick}`; docs/bisnavd.md "Backends").
//
//  * vehicle sim: sim::Simulation (world, car, odometry, pedestrians) from the scenario; act()
//    steps it by dt. Time base: simulation time.
//  * vehicle can: drivers/can CanVehicle over a CanBus (PF_CAN socket on `interface`, or an
//    inherited fd carrying struct can_frame records - the integration tests pass one end of a
//    socketpair, exactly the production code path after the socket is obtained). sense() drains the
//    received frames and dead-reckons the odometry pose from WHEELS (rear wheel speeds + front
//    steering held over the period, the exact arc of the kinematic model, as SimOdometry does).
//    Time base: steady clock since the backend was made.
//  * laser sim: the simulation's laser (needs vehicle sim); laser sick: drivers/laser SickLaser
//    (its own TCP thread; scans stamped with the backend's time base).
// Staleness (stop the car): staleReason() is non-empty when the CAN feedback is older than its
// timeouts (WHEELS 0.1 s, STATUS 0.5 s by default), the drive reports e-stop or a fault, or the
// newest laser scan is older than laser_timeout_s (or none arrived yet). The control thread then
// commands stop whatever the mission state, and reports the reason (controlLaw.reason, errors[]).
// Thread-safety: control thread only (construction and metrics from the owner's thread).
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "drivers/sim/simulation.hpp"
#include "navigation/core/clock.hpp"
#include "navigation/core/command.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/odometry.hpp"
#include "navigation/core/result.hpp"
#include "server/runtime/scenario_config.hpp"
#include "server/runtime/server_config.hpp"

namespace bisnav {

class ControlBackend {
 public:
  virtual ~ControlBackend() = default;
  virtual std::string name() const = 0;  // "sim", "sim+sick", "can+sick"
  // Start of a tick: read the inputs (drain CAN frames, take the newest scan, check freshness).
  virtual void sense() = 0;
  virtual double time() const = 0;  // s, the time base of every stamp
  virtual const OdometrySample& odometry() const = 0;
  virtual const OdometryPose& odometryPose() const = 0;
  virtual std::shared_ptr<const LaserScan> newScan() const = 0;     // completed since the previous sense(), or null
  virtual std::shared_ptr<const LaserScan> latestScan() const = 0;  // newest, may be old, or null
  // A second laser's scan completed since the previous sense(), or null: a configured rear SICK scanner
  // (backend.sick_rear, either vehicle; once configured, its silence is a stale input like the front
  // scanner's), else the sim backend's scenario rear_laser (simulated: never stale). It adds sightings
  // behind the car (MissionRunner::observeAuxScan).
  virtual std::shared_ptr<const LaserScan> newRearScan() const { return nullptr; }
  virtual double speed() const = 0;     // m/s, signed speed of F (sim: true; can: from the wheels)
  virtual double phiFront() const = 0;  // rad, measured
  virtual double phiRear() const = 0;   // rad
  virtual const std::vector<sim::Pedestrian>& pedestrians() const;  // the simulation's; empty otherwise
  // Why the inputs cannot be trusted at this tick, or "" (set by sense()).
  virtual const std::string& staleReason() const = 0;
  // The command to the vehicle port (sim: steps the simulation by dt). false = not delivered.
  virtual bool act(const Command& cmd, double dt) = 0;
  // Prometheus lines of the backend (rejected CAN frames, laser parse errors, ...).
  virtual void metrics(std::ostream&) const {}
};

// Builds the configured backend. sim_clock: set by the caller each tick to time() for the sim
// backend (the SICK driver of vehicle sim stamps with it).
Result<std::unique_ptr<ControlBackend>> makeControlBackend(const ServerConfig& cfg, const ScenarioConfig& scenario,
                                                           std::shared_ptr<const VehicleModel> model,
                                                           std::shared_ptr<const sim::World> world,
                                                           const ManualClock& sim_clock);

}  // namespace bisnav
