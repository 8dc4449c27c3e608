#pragma once
// Scripted pedestrians: deterministic interference for tests and demonstrations (e.g. "a person
// steps out between two parked cars when the car comes near, stands in the lane, then walks on").
// Each pedestrian stands at `start` until its trigger fires, then walks its waypoints in order at
// `speed`, waiting `wait` seconds on each; after the last waypoint it stands there. Once fired, the
// script runs to its end (a trigger fires at most once).
//
// Trigger: the car's footprint (map-frame polygon of CarView; the car's reference point when the
// footprint is empty) comes within `within` metres of `point` (distance 0 inside the polygon), and
// the simulated time is >= `not_before`. within < 0 means "no car condition" (time only).
//
// Scripted pedestrians do not react to the car or to other pedestrians (like replayed ones) and do
// not check walls: a script is the author's responsibility (validateAgainst() reports a leg that
// crosses a static obstacle). Map frame, metres, seconds of simulated time. Single-threaded.
#include <string>
#include <vector>

#include "drivers/sim/pedestrians.hpp"
#include "navigation/core/result.hpp"

namespace bisnav::sim {

struct ScriptWaypoint {
  Vec2 p = Vec2::Zero();  // m
  double wait = 0.0;      // s, standing time on arrival (>= 0)
};

struct ScriptedPedestrianConfig {
  Vec2 start = Vec2::Zero();             // m, where it stands until triggered
  std::vector<ScriptWaypoint> waypoints;  // walked in order after the trigger (may be empty)
  double speed = 1.3;                     // m/s, walking speed (> 0)
  double radius = 0.25;                   // m
  Vec2 trigger_point = Vec2::Zero();      // m
  double trigger_within = 5.0;            // m, car-to-point distance that fires; < 0: time only
  double not_before = 0.0;                // s, simulated time before which it cannot fire
};

enum class ScriptPhase { kWaiting, kWalking, kStanding, kDone };

class ScriptedPedestrians final : public PedestrianSource {
 public:
  // ids are id_base + index.
  ScriptedPedestrians(std::vector<ScriptedPedestrianConfig> configs, int id_base);

  void step(double t, double dt, const World& world, const CarView& car, const std::vector<Pedestrian>& others) override;
  void appendActive(std::vector<Pedestrian>* out) const override;

  std::size_t size() const { return agents_.size(); }
  ScriptPhase phase(std::size_t i) const { return agents_[i].phase; }
  double firedAt(std::size_t i) const { return agents_[i].fired_at; }  // s, < 0 before the trigger

  // Error naming the pedestrian and leg when the start or a leg (start -> wp 0 -> wp 1 ...) enters or
  // crosses a static obstacle of the world (inflated by the radius).
  static Status validateAgainst(const std::vector<ScriptedPedestrianConfig>& configs, const World& world);

 private:
  struct Agent {
    ScriptedPedestrianConfig cfg;
    Pedestrian p;
    ScriptPhase phase = ScriptPhase::kWaiting;
    std::size_t next = 0;     // index of the waypoint walked to / stood on
    double stand_left = 0.0;  // s
    double fired_at = -1.0;   // s
  };
  std::vector<Agent> agents_;
};

// Distance from p to the car (footprint polygon, 0 inside; reference point without a footprint).
double carDistance(const CarView& car, const Vec2& p);

}  // namespace bisnav::sim
