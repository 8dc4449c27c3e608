#pragma once
// sim::Simulation: world + vehicle (actuators) + laser + odometry + pedestrians + collision
// accounting, advanced by step(command, dt) on simulated time. The default vehicle backend
// (architecture.md, drivers/sim) and the core of the scenario runner.
//
// Time: t = ticks * dt exactly (integer tick counter, no drift). In one step the order is:
// vehicle moves under cmd for dt, pedestrians step to the new t, collisions are accounted,
// odometry is sampled at the new t, and every laser scan whose sweep has ended by the new t is
// produced (scan k starts at k * period; vehicle poses between ticks are interpolated).
// Several seeded streams (laser, odometry, slip, crowds) derive from one seed: same seed and same
// commands -> identical outputs.
//
// Thread-safety: Simulation is single-threaded (one control thread calls step and the
// accessors). SimPorts adapts it to the VehiclePort/LaserPort contract (navigation/core/ports.hpp)
// for a server whose control thread and simulator thread differ: the simulator thread calls
// ports.pendingCommand() -> sim.step() -> ports.publish(sim); other threads use the ports.
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "drivers/sim/collision.hpp"
#include "drivers/sim/laser.hpp"
#include "drivers/sim/odometry.hpp"
#include "drivers/sim/pedestrians.hpp"
#include "drivers/sim/vehicle.hpp"
#include "drivers/sim/world.hpp"
#include "navigation/core/ports.hpp"

namespace bisnav::sim {

struct SimulationConfig {
  VehicleState initial;          // true start (map frame)
  LaserConfig laser;             // vehicle_from_laser is taken from the vehicle params unless laser_pose_set
  bool laser_pose_set = false;
  // An optional second laser (e.g. on the rear bumper facing back; its mount in vehicle_from_laser):
  // scans of its own (newRearScans), its own noise stream; the front laser's are unchanged by it.
  std::optional<LaserConfig> rear_laser;
  OdometryNoiseConfig odometry;
  ActuatorConfig actuators;
  std::uint64_t seed = 1;
  double moving_speed = 0.05;    // m/s, at-fault threshold
};

class Simulation {
 public:
  Simulation(std::shared_ptr<const World> world, std::shared_ptr<const VehicleModel> model, SimulationConfig cfg);

  // Pedestrian sources are stepped in the order added.
  void addPedestrians(std::unique_ptr<PedestrianSource> source);

  void step(const Command& cmd, double dt);

  double time() const { return t_; }
  std::uint64_t ticks() const { return ticks_; }
  const VehicleState& trueState() const { return vehicle_.state(); }
  double phiRear() const { return vehicle_.phiRear(); }
  const OdometrySample& odometry() const { return odometry_.last(); }
  const OdometryPose& odometryPose() const { return odometry_.pose(); }
  // Scans completed during the last step (usually 0 or 1), oldest first.
  const std::vector<std::shared_ptr<const LaserScan>>& newScans() const { return new_scans_; }
  std::shared_ptr<const LaserScan> latestScan() const { return latest_scan_; }
  // The second laser's scans completed during the last step (empty without one).
  const std::vector<std::shared_ptr<const LaserScan>>& newRearScans() const { return new_rear_scans_; }
  const std::vector<Pedestrian>& pedestrians() const { return peds_; }
  // Summed over the sources (replays with a spawn clearance).
  std::size_t spawnsLeftOut() const;
  const CollisionMonitor& collisions() const { return collisions_; }
  std::vector<Vec2> footprint() const;
  VehicleFeedback feedback() const;
  double distance() const { return distance_; }  // m travelled by R (true)
  const World& world() const { return *world_; }
  const VehicleModel& model() const { return *model_; }
  const SimulationConfig& config() const { return cfg_; }

  Pose2 poseAt(double t) const;  // true vehicle pose interpolated from the recent history (last 2 s)

 private:
  std::shared_ptr<const World> world_;
  std::shared_ptr<const VehicleModel> model_;
  SimulationConfig cfg_;
  SimVehicle vehicle_;
  SimOdometry odometry_;
  SimLaser laser_;
  std::optional<SimLaser> rear_laser_;
  CollisionMonitor collisions_;
  std::vector<std::unique_ptr<PedestrianSource>> sources_;
  std::vector<Pedestrian> peds_;
  std::deque<std::pair<double, Pose2>> history_;
  std::vector<std::shared_ptr<const LaserScan>> new_scans_;
  std::shared_ptr<const LaserScan> latest_scan_;
  double t_ = 0.0;
  double dt_ = 0.05;
  std::uint64_t ticks_ = 0;
  std::uint64_t next_scan_ = 0;  // index of the next scan
  std::vector<std::shared_ptr<const LaserScan>> new_rear_scans_;
  std::uint64_t next_rear_scan_ = 0;
  // Every scan of `laser` whose sweep has ended by t_, from index *next on, appended to *out.
  void produceScans(SimLaser& laser, std::uint64_t* next, std::vector<std::shared_ptr<const LaserScan>>* out);
  std::vector<int> scan_hits_;  // the pedestrians the last scan's beams returned from (collision diagnosis)
  double distance_ = 0.0;
};

// VehiclePort + LaserPort over a Simulation (see the thread-safety note above).
class SimPorts final : public VehiclePort, public LaserPort {
 public:
  bool send(const Command& cmd, double stamp) override;
  std::optional<VehicleFeedback> latestFeedback() const override;
  std::shared_ptr<const LaserScan> latestScan() const override;

  Command pendingCommand() const;    // the last command sent (stop before any)
  void publish(const Simulation& sim);

 private:
  mutable std::mutex mu_;
  Command cmd_;
  std::optional<VehicleFeedback> feedback_;
  std::shared_ptr<const LaserScan> scan_;
};

}  // namespace bisnav::sim
