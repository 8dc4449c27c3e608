#include "drivers/sim/simulation.hpp"

#include <cmath>

#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav::sim {
namespace {

// Independent streams from one seed (splitmix64 of seed + stream number).
std::uint64_t streamSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

LaserConfig laserWithPose(LaserConfig l, const VehicleModel& m, bool set) {
  if (!set) l.vehicle_from_laser = m.params().vehicle_from_laser;
  return l;
}

}  // namespace

Simulation::Simulation(std::shared_ptr<const World> world, std::shared_ptr<const VehicleModel> model, SimulationConfig cfg)
    : world_(std::move(world)),
      model_(std::move(model)),
      cfg_(std::move(cfg)),
      vehicle_(model_, cfg_.actuators, cfg_.initial, streamSeed(cfg_.seed, 1)),
      odometry_(model_, cfg_.odometry, streamSeed(cfg_.seed, 2)),
      laser_(laserWithPose(cfg_.laser, *model_, cfg_.laser_pose_set), streamSeed(cfg_.seed, 3)),
      collisions_(cfg_.moving_speed) {
  if (cfg_.rear_laser) rear_laser_.emplace(*cfg_.rear_laser, streamSeed(cfg_.seed, 7));
  collisions_.setStoppingDecel(model_->params().limits.a_max);  // the drive's acceleration saturation
  history_.emplace_back(0.0, cfg_.initial.pose());
  odometry_.measure(0.0, cfg_.initial.v, cfg_.initial.phi);
}

void Simulation::addPedestrians(std::unique_ptr<PedestrianSource> source) {
  CarView car{vehicle_.state(), footprint()};
  source->step(t_, 0.0, *world_, car, {});
  sources_.push_back(std::move(source));
  peds_.clear();
  for (const auto& s : sources_) s->appendActive(&peds_);
}

std::vector<Vec2> Simulation::footprint() const { return model_->footprintAt(vehicle_.state().pose()); }

Pose2 Simulation::poseAt(double t) const {
  if (history_.empty()) return vehicle_.state().pose();
  if (t <= history_.front().first) return history_.front().second;
  if (t >= history_.back().first) return history_.back().second;
  for (std::size_t i = 1; i < history_.size(); ++i) {
    if (history_[i].first >= t) {
      const auto& [ta, a] = history_[i - 1];
      const auto& [tb, b] = history_[i];
      const double u = (t - ta) / (tb - ta);
      return Pose2{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), wrapAngle(a.theta + u * angleDiff(b.theta, a.theta))};
    }
  }
  return history_.back().second;
}

void Simulation::step(const Command& cmd, double dt) {
  new_scans_.clear();
  new_rear_scans_.clear();
  if (!(dt > 0.0)) return;
  dt_ = dt;
  const Pose2 before = vehicle_.state().pose();
  vehicle_.step(cmd, dt);
  ++ticks_;
  t_ = static_cast<double>(ticks_) * dt;
  const VehicleState& s = vehicle_.state();
  distance_ += std::hypot(s.x - before.x, s.y - before.y);
  history_.emplace_back(t_, s.pose());
  while (history_.size() > 2 && history_.front().first < t_ - 2.0) history_.pop_front();

  // Pedestrians: each source sees the others' state of the previous tick.
  const CarView car{s, footprint()};
  const std::vector<Pedestrian> prev = peds_;
  for (auto& src : sources_) src->step(t_, dt, *world_, car, prev);
  peds_.clear();
  for (const auto& src : sources_) src->appendActive(&peds_);

  collisions_.update(t_, car.footprint, s.v, *world_, peds_);
  odometry_.measure(t_, s.v, s.phi);

  produceScans(laser_, &next_scan_, &new_scans_);
  if (!new_scans_.empty()) latest_scan_ = new_scans_.back();
  if (rear_laser_) produceScans(*rear_laser_, &next_rear_scan_, &new_rear_scans_);
}

void Simulation::produceScans(SimLaser& laser, std::uint64_t* next, std::vector<std::shared_ptr<const LaserScan>>* out) {
  const double period = laser.config().period;
  const double sweep = laser.sweepTime();
  while (static_cast<double>(*next) * period + sweep <= t_ + 1e-9) {
    const double stamp = static_cast<double>(*next) * period;
    out->push_back(
        std::make_shared<LaserScan>(laser.scan(stamp, [this](double tt) { return poseAt(tt); }, *world_, peds_, &scan_hits_)));
    collisions_.markObserved(scan_hits_, t_);  // ground truth for the unseen-contact diagnosis
    ++*next;
  }
}

VehicleFeedback Simulation::feedback() const {
  VehicleFeedback f;
  f.stamp = t_;
  f.odometry = odometry_.last();
  f.phi_rear = vehicle_.phiRear();
  return f;
}

bool SimPorts::send(const Command& cmd, double /*stamp*/) {
  std::lock_guard<std::mutex> lock(mu_);
  cmd_ = cmd;
  return true;
}

std::optional<VehicleFeedback> SimPorts::latestFeedback() const {
  std::lock_guard<std::mutex> lock(mu_);
  return feedback_;
}

std::shared_ptr<const LaserScan> SimPorts::latestScan() const {
  std::lock_guard<std::mutex> lock(mu_);
  return scan_;
}

Command SimPorts::pendingCommand() const {
  std::lock_guard<std::mutex> lock(mu_);
  return cmd_;
}

void SimPorts::publish(const Simulation& sim) {
  auto fb = sim.feedback();
  auto scan = sim.latestScan();
  std::lock_guard<std::mutex> lock(mu_);
  feedback_ = fb;
  scan_ = std::move(scan);
}

std::size_t Simulation::spawnsLeftOut() const {
  std::size_t n = 0;
  for (const auto& src : sources_) n += src->spawnsLeftOut();
  return n;
}

}  // namespace bisnav::sim
