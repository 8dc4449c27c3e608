#include "server/runtime/control_backend.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <fcntl.h>

#include "drivers/can/vehicle_can.hpp"
#include "drivers/laser/sick_laser.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {

namespace {

const std::vector<sim::Pedestrian> kNoPedestrians;

std::string ms(double s) { return std::to_string(static_cast<long>(std::lround(s * 1000.0))) + " ms"; }

// Steady clock since construction: the time base of the hardware backends.
class UptimeClock final : public Clock {
 public:
  double now() const override { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// A SICK laser behind either vehicle: newest-scan tracking and the freshness rule. `name` is "" for the
// front scanner and "rear" for backend.sick_rear (stale messages and metric names say which).
class SickInput {
 public:
  SickInput(const std::string& host, int port, double timeout_s, const Pose2& vehicle_from_laser, const Clock& clock,
            std::string name = "")
      : timeout_s_(timeout_s),
        scan_what_(name.empty() ? "laser scan" : name + " laser scan"),
        metric_prefix_(name.empty() ? "bisnav_laser_" : "bisnav_" + name + "_laser_") {
    laser::SickLaserOptions o;
    o.host = host;
    o.port = port;
    o.vehicle_from_laser = vehicle_from_laser;
    o.silence_timeout_s = std::max(0.5, timeout_s);
    laser_ = std::make_unique<laser::SickLaser>(o, clock);
  }
  // The front scanner (backend.sick) and the optional rear one (backend.sick_rear) of a configuration.
  static std::unique_ptr<SickInput> front(const ServerConfig& cfg, const Pose2& vehicle_from_laser, const Clock& clock) {
    return std::make_unique<SickInput>(cfg.sick_host, cfg.sick_port, cfg.laser_timeout_s, vehicle_from_laser, clock);
  }
  static std::unique_ptr<SickInput> rear(const ServerConfig& cfg, const Clock& clock) {
    if (!cfg.sick_rear) return nullptr;
    return std::make_unique<SickInput>(cfg.sick_rear_host, cfg.sick_rear_port, cfg.laser_timeout_s,
                                       Pose2{cfg.sick_rear_mount_x, cfg.sick_rear_mount_y, cfg.sick_rear_mount_yaw}, clock,
                                       "rear");
  }
  // Returns the new scan since the previous call (or null) and updates `stale` ("" when fresh).
  std::shared_ptr<const LaserScan> sense(double now, std::string& stale) {
    latest_ = laser_->latestScan();
    std::shared_ptr<const LaserScan> fresh;
    if (latest_ && latest_->stamp > last_stamp_) fresh = latest_, last_stamp_ = latest_->stamp;
    if (!latest_) {
      stale = "no " + scan_what_ + " from the SICK scanner yet (" + laser_->lastError() + ")";
    } else if (now - latest_->stamp > timeout_s_) {
      stale = "no " + scan_what_ + " for " + ms(now - latest_->stamp) + " (limit " + ms(timeout_s_) + ")";
    }
    return fresh;
  }
  const std::shared_ptr<const LaserScan>& latest() const { return latest_; }
  void metrics(std::ostream& o) const {
    const std::string& p = metric_prefix_;
    o << "# TYPE " << p << "scans_total counter\n" << p << "scans_total " << laser_->scans() << "\n";
    o << "# TYPE " << p << "parse_errors_total counter\n" << p << "parse_errors_total " << laser_->parseErrors() << "\n";
    o << "# TYPE " << p << "connected gauge\n" << p << "connected " << (laser_->connected() ? 1 : 0) << "\n";
  }

 private:
  double timeout_s_;
  std::string scan_what_;      // "laser scan" | "rear laser scan" (stale messages)
  std::string metric_prefix_;  // "bisnav_laser_" | "bisnav_rear_laser_"

  std::unique_ptr<laser::SickLaser> laser_;
  std::shared_ptr<const LaserScan> latest_;
  double last_stamp_ = -1e300;
};

class SimBackend final : public ControlBackend {
 public:
  SimBackend(const ServerConfig& cfg, const ScenarioConfig& sc, std::shared_ptr<const VehicleModel> model,
             std::shared_ptr<const sim::World> world, const ManualClock& clock)
      : sim_(std::make_unique<sim::Simulation>(std::move(world), model, sc.sim)) {
    // The scenario's pedestrians (replays, social crowds, scripted ones; checked by makeControlBackend).
    (void)addScenarioPedestrians(sc, sim_->world(), sc.sim.seed, sim_.get());
    if (cfg.laser == "sick") sick_ = SickInput::front(cfg, sc.vehicle.vehicle_from_laser, clock);
    rear_ = SickInput::rear(cfg, clock);
  }
  std::string name() const override { return sick_ ? "sim+sick" : "sim"; }
  void sense() override {
    stale_.clear();
    if (sick_) {
      new_scan_ = sick_->sense(sim_->time(), stale_);
    } else {
      const auto& s = sim_->newScans();
      new_scan_ = s.empty() ? nullptr : s.back();
    }
    if (rear_) {
      std::string rear_stale;
      new_rear_scan_ = rear_->sense(sim_->time(), rear_stale);
      if (stale_.empty()) stale_ = std::move(rear_stale);
    } else {
      const auto& r = sim_->newRearScans();
      new_rear_scan_ = r.empty() ? nullptr : r.back();
    }
  }
  double time() const override { return sim_->time(); }
  const OdometrySample& odometry() const override { return sim_->odometry(); }
  const OdometryPose& odometryPose() const override { return sim_->odometryPose(); }
  std::shared_ptr<const LaserScan> newScan() const override { return new_scan_; }
  std::shared_ptr<const LaserScan> latestScan() const override { return sick_ ? sick_->latest() : sim_->latestScan(); }
  std::shared_ptr<const LaserScan> newRearScan() const override { return new_rear_scan_; }
  double speed() const override { return sim_->trueState().v; }
  double phiFront() const override { return sim_->trueState().phi; }
  double phiRear() const override { return sim_->phiRear(); }
  const std::vector<sim::Pedestrian>& pedestrians() const override { return sim_->pedestrians(); }
  const std::string& staleReason() const override { return stale_; }
  bool act(const Command& cmd, double dt) override {
    sim_->step(cmd, dt);
    return true;
  }
  void metrics(std::ostream& o) const override {
    if (sick_) sick_->metrics(o);
    if (rear_) rear_->metrics(o);
  }

 private:
  std::unique_ptr<sim::Simulation> sim_;
  std::unique_ptr<SickInput> sick_, rear_;
  std::shared_ptr<const LaserScan> new_scan_, new_rear_scan_;
  std::string stale_;
};

class CanBackend final : public ControlBackend {
 public:
  CanBackend(can::CanBus bus, const ServerConfig& cfg, const ScenarioConfig& sc, std::shared_ptr<const VehicleModel> model)
      : model_(std::move(model)), wheels_timeout_(cfg.can_wheels_timeout_s), status_timeout_(cfg.can_status_timeout_s) {
    can::CanVehicleOptions o;
    o.wheels_timeout_s = cfg.can_wheels_timeout_s;
    o.status_timeout_s = cfg.can_status_timeout_s;
    o.v_abs_max = std::max(sc.vehicle.limits.v_max, sc.vehicle.limits.v_reverse_max);
    o.phi_abs_max = sc.vehicle.limits.phi_max;
    vehicle_ = std::make_unique<can::CanVehicle>(std::move(bus), clock_, o);
    sick_ = SickInput::front(cfg, sc.vehicle.vehicle_from_laser, clock_);
    rear_ = SickInput::rear(cfg, clock_);
  }
  std::string name() const override { return "can+sick"; }
  void sense() override {
    now_ = clock_.now();
    stale_.clear();
    vehicle_->poll();
    if (const auto fb = vehicle_->latestFeedback()) {
      integrate(*fb);
      if (fb->estop) stale_ = "drive reports the emergency stop";
      else if (fb->fault) stale_ = "drive reports a fault";
      else if (!vehicle_->fresh(now_)) stale_ = "no CAN feedback for " + ms(now_ - fb->stamp) + " (WHEELS limit " +
                                              ms(wheels_timeout_s()) + ", STATUS limit " + ms(status_timeout_s()) + ")";
    } else {
      stale_ = "no CAN feedback from the drive yet";
    }
    std::string laser_stale;
    new_scan_ = sick_->sense(now_, laser_stale);
    if (stale_.empty()) stale_ = std::move(laser_stale);
    if (rear_) {
      std::string rear_stale;
      new_rear_scan_ = rear_->sense(now_, rear_stale);
      if (stale_.empty()) stale_ = std::move(rear_stale);
    }
    if (stale_.empty() && send_failed_) stale_ = "CAN transmit queue full: the last command was not sent";
  }
  double time() const override { return now_; }
  const OdometrySample& odometry() const override { return odo_; }
  const OdometryPose& odometryPose() const override { return pose_; }
  std::shared_ptr<const LaserScan> newScan() const override { return new_scan_; }
  std::shared_ptr<const LaserScan> latestScan() const override { return sick_->latest(); }
  std::shared_ptr<const LaserScan> newRearScan() const override { return new_rear_scan_; }
  double speed() const override { return v_front_; }
  double phiFront() const override { return odo_.phi; }
  double phiRear() const override { return phi_rear_; }
  const std::string& staleReason() const override { return stale_; }
  bool act(const Command& cmd, double) override {
    send_failed_ = !vehicle_->send(cmd, now_);
    return !send_failed_;
  }
  void metrics(std::ostream& o) const override {
    o << "# TYPE bisnav_can_rejected_frames_total counter\nbisnav_can_rejected_frames_total " << vehicle_->rejectedFrames() << "\n";
    o << "# TYPE bisnav_can_queue_full_total counter\nbisnav_can_queue_full_total " << vehicle_->queueFullDrops() << "\n";
    sick_->metrics(o);
    if (rear_) rear_->metrics(o);
  }

 private:
  double wheels_timeout_s() const { return wheels_timeout_; }
  double status_timeout_s() const { return status_timeout_; }
  // Dead reckoning: the previous measurement held over [previous stamp, this stamp] (exact arc).
  void integrate(const VehicleFeedback& fb) {
    if (have_ && fb.stamp <= odo_.stamp) return;  // no new WHEELS frame
    if (have_) {
      const double dt = fb.stamp - odo_.stamp;
      const double phi_m = odo_.phi;
      const double f = model_->rearSteer(phi_m);
      const double v_f = odo_.vRear() * std::cos(f) / std::cos(phi_m);
      VehicleState s{pose_.odom_from_vehicle.x, pose_.odom_from_vehicle.y, pose_.odom_from_vehicle.theta, phi_m, 0.0};
      const VehicleState n = model_->step(s, v_f, 0.0, dt);
      pose_.odom_from_vehicle = Pose2{n.x, n.y, n.theta};
      pose_.distance += std::abs(odo_.vRear()) * dt;
    }
    odo_ = fb.odometry;
    odo_.stamp = fb.stamp;
    pose_.stamp = fb.stamp;
    phi_rear_ = fb.phi_rear;
    v_front_ = odo_.vRear() * std::cos(model_->rearSteer(odo_.phi)) / std::cos(odo_.phi);
    have_ = true;
  }

  std::shared_ptr<const VehicleModel> model_;
  double wheels_timeout_, status_timeout_;
  UptimeClock clock_;
  std::unique_ptr<can::CanVehicle> vehicle_;
  std::unique_ptr<SickInput> sick_, rear_;
  double now_ = 0.0;
  bool have_ = false, send_failed_ = false;
  OdometrySample odo_;
  OdometryPose pose_;
  double phi_rear_ = 0.0, v_front_ = 0.0;
  std::shared_ptr<const LaserScan> new_scan_, new_rear_scan_;
  std::string stale_;
};

}  // namespace

const std::vector<sim::Pedestrian>& ControlBackend::pedestrians() const { return kNoPedestrians; }

Result<std::unique_ptr<ControlBackend>> makeControlBackend(const ServerConfig& cfg, const ScenarioConfig& scenario,
                                                           std::shared_ptr<const VehicleModel> model,
                                                           std::shared_ptr<const sim::World> world,
                                                           const ManualClock& sim_clock) {
  if (cfg.vehicle == "sim") {
    if (auto st = sim::ScriptedPedestrians::validateAgainst(scenario.scripted, *world); !st) return st.error();
    return std::unique_ptr<ControlBackend>(new SimBackend(cfg, scenario, std::move(model), std::move(world), sim_clock));
  }
  if (cfg.vehicle != "can") return makeError(ErrorCode::kInvalidArgument, "backend.vehicle '" + cfg.vehicle + "' is not sim|can");
  if (cfg.laser != "sick") {
    return makeError(ErrorCode::kInvalidArgument, "backend.laser: sim needs backend.vehicle: sim (the simulated laser sees "
                                                  "the simulated world); use laser: sick with vehicle: can");
  }
  if (cfg.can_fd >= 0 && ::fcntl(cfg.can_fd, F_GETFD) < 0) {
    return makeError(ErrorCode::kInvalidArgument, "backend.can.fd " + std::to_string(cfg.can_fd) + " is not an open file descriptor",
                     "fd is for a socket inherited from the parent process (tests); use interface: can0 on the car");
  }
  Result<can::CanBus> bus = cfg.can_fd >= 0 ? Result<can::CanBus>(can::CanBus::fromFd(cfg.can_fd))
                                            : can::CanBus::openSocketCan(cfg.can_interface);
  if (!bus) {
    Error e = bus.error();
    e.message = "backend.can: " + e.message;
    return e;
  }
  return std::unique_ptr<ControlBackend>(new CanBackend(std::move(*bus), cfg, scenario, std::move(model)));
}

}  // namespace bisnav
