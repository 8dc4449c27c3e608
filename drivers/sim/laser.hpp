#pragma once
// A SICK-like planar laser (issue 3 §4): `beams` beams over `fov` centred on the laser's x axis
// (default 361 beams, 180°, 0.5° steps), range_max 50 m, one scan every `period` (140 ms, the
// paper's), Gaussian range noise sigma (1 cm), and an intensity per beam = surface reflectivity
// (reflectors ~0.95, other surfaces <= 0.3, pedestrians 0.15) plus Gaussian noise, clamped to [0, 1].
// A beam without a return reports range_max (LaserScan::valid() is false for it).
// Motion distortion (optional): beam i is cast from the laser pose at stamp + i * sweep_time/(n-1)
// instead of one pose for the whole scan.
// Deterministic: one std::mt19937_64 seeded at construction. Not thread-safe (one caller).
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "drivers/sim/pedestrians.hpp"
#include "navigation/core/laser_scan.hpp"

namespace bisnav::sim {

class World;

struct LaserConfig {
  int beams = 361;
  double fov = 3.141592653589793;   // rad
  double range_min = 0.05;          // m
  double range_max = 50.0;          // m
  double period = 0.14;             // s between scan starts
  double range_sigma = 0.01;        // m
  double intensity_sigma = 0.02;
  double pedestrian_reflectivity = 0.15;
  bool motion_distortion = false;
  double sweep_time = 0.0;          // s, duration of one sweep when motion_distortion (0 = period / 2)
  Pose2 vehicle_from_laser{1.55, 0.0, 0.0};
};

// A safety scanner on the middle of the rear bumper (x = rear_x in the R frame) facing back: 271 beams
// over 270 deg, 20 m, a scan every 0.1 s (`bisnav sim --rear-laser`, tests).
inline LaserConfig rearBumperLaser(double rear_x) {
  LaserConfig l;
  l.beams = 271;
  l.fov = 1.5 * 3.141592653589793;
  l.range_max = 20.0;
  l.period = 0.1;
  l.vehicle_from_laser = Pose2{rear_x, 0.0, 3.141592653589793};
  return l;
}

class SimLaser {
 public:
  SimLaser(const LaserConfig& cfg, std::uint64_t seed);
  const LaserConfig& config() const { return cfg_; }
  double sweepTime() const;

  // One scan starting at `stamp`. map_from_vehicle_at(t) gives the vehicle pose at time t in
  // [stamp, stamp + sweepTime()] (only called at `stamp` without motion distortion). hit_pedestrians
  // (optional, ground truth for the collision diagnosis): cleared, then the id of every pedestrian that
  // returned at least one beam, once each.
  LaserScan scan(double stamp, const std::function<Pose2(double)>& map_from_vehicle_at, const World& world,
                 const std::vector<Pedestrian>& pedestrians, std::vector<int>* hit_pedestrians = nullptr);

  // Noise-free ranges and reflectivities for one laser pose (benchmarks, tests).
  void castExact(const Pose2& map_from_laser, const World& world, const std::vector<Pedestrian>& pedestrians,
                 std::vector<double>* ranges, std::vector<double>* reflectivity) const;

 private:
  LaserConfig cfg_;
  std::mt19937_64 rng_;
  std::vector<Vec2> dirs_laser_;  // unit beam directions in the laser frame
};

}  // namespace bisnav::sim
