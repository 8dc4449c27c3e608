#pragma once
// Pedestrians in the simulated world: a common state and the source interface that the replay
// (trajectory_replay.hpp) and the social-force crowd (social_force.hpp) implement.
// Map frame, metres, seconds of simulated time. Single-threaded (the simulation's step).
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/core/vehicle_state.hpp"

namespace bisnav::sim {

class World;

enum class PedestrianKind { kReplay, kSocial, kAggressive };

struct Pedestrian {
  int id = 0;                      // unique in the simulation
  Vec2 position = Vec2::Zero();    // m
  Vec2 velocity = Vec2::Zero();    // m/s
  double radius = 0.25;            // m
  PedestrianKind kind = PedestrianKind::kReplay;
};

// What a pedestrian source may see of the car when it steps.
struct CarView {
  VehicleState state;
  std::vector<Vec2> footprint;  // map-frame polygon
};

class PedestrianSource {
 public:
  virtual ~PedestrianSource() = default;
  // Advance to time t (s). Called with increasing t; dt = t - previous t.
  virtual void step(double t, double dt, const World& world, const CarView& car,
                    const std::vector<Pedestrian>& others) = 0;
  // Append the pedestrians present at the current time.
  virtual void appendActive(std::vector<Pedestrian>* out) const = 0;
  // Pedestrians the source left out because they would have appeared next to the car.
  virtual std::size_t spawnsLeftOut() const { return 0; }
};

}  // namespace bisnav::sim
