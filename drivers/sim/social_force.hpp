#pragma once
// Simulated pedestrians with the social force model (Helbing & Molnár 1995; Helbing, Farkas &
// Vicsek 2000): m dv/dt = m (v0 e - v) / tau + sum_j A exp((r_ij - d_ij) / B) n_ij
//                        + sum_walls A_w exp((r_i - d_iW) / B_w) n_iW + car term.
// Agents walk between goals drawn uniformly in a region (free points in straight-line view when
// one is found) and pick a new goal on arrival. The car repels like a wall (its footprint polygon) unless the agent is aggressive.
// Aggressive agents ("crossers") ignore the car and pick goals that cross in front of it: a point
// beyond the car's path, some metres ahead of the car, on the far side, whenever the car is within
// cross_trigger metres when they pick a goal; after a crossing the next goal is an ordinary one.
// Hard constraint: a step whose straight move would cross or enter a static obstacle is refused
// (the agent stops and re-targets), so no agent ever passes through a wall. Nor through the car (session
// 13): a step that would take an agent's disc deeper into the car's footprint is not taken as it is;
// the agent slides along the body (the step's component into the nearest edge dropped; session 14), or
// stands at a corner where that too goes deeper (aggressive agents ignore the car's repulsion, not its
// body). Standing at every touch kept crossers pressed to the stopped car's bumper for 5-10 s. Before
// session 13, crossers walked through the stopped car and came out beside or behind it, unseen by its
// front laser (exec_aggressive seeds 18, 19: the two at-fault contacts left, each with a crosser who
// had walked through the car 10 s before).
// Patience: an agent held below stuck_speed for stuck_s while its goal is still ahead (pressed by the
// car's repulsion against a parked car, or goal-attraction and repulsion in balance: the social force
// model's local minimum) gives up that goal and picks an ordinary one away from the direction that held it, as a person
// turns away. Without it an agent stood pinned beside the stopped car for 50-65 s (exec_aggressive seeds 7, 11).
// Deterministic: one std::mt19937_64 seeded at construction. Single-threaded.
#include <cstdint>
#include <random>
#include <vector>

#include "drivers/sim/pedestrians.hpp"

namespace bisnav::sim {

struct SocialForceConfig {
  int count = 20;
  Vec2 region_min = Vec2::Zero(), region_max = Vec2(10.0, 10.0);  // m, where goals (and starts) are drawn
  double speed = 1.3;             // m/s, mean desired speed
  double speed_sigma = 0.2;       // m/s
  double tau = 0.5;               // s, relaxation time
  double radius = 0.25;           // m
  double a_ped = 2.1, b_ped = 0.3;     // m/s^2, m: agent-agent repulsion
  double a_wall = 10.0, b_wall = 0.2;  // m/s^2, m: agent-obstacle repulsion
  double a_car = 6.0, b_car = 0.4;     // m/s^2, m: agent-car repulsion
  double aggressive_fraction = 0.0;    // [0, 1]: share of agents that cross in front of the car
  double cross_ahead = 5.0;            // m, how far ahead of the car crossers aim
  double cross_trigger = 20.0;         // m, a crosser starts a crossing when the car is this close
  double interaction_range = 3.0;      // m, forces ignored beyond
  double stuck_s = 3.0;                // s, patience before a held agent re-targets (0 = never)
  double stuck_speed = 0.15;           // m/s, "held": slower than this with the goal > 0.5 m away
  int id_base = 10000;
};

class SocialForceCrowd final : public PedestrianSource {
 public:
  // Start points and goals are sampled in the region's free space (>= radius + 0.2 m from obstacles).
  SocialForceCrowd(const SocialForceConfig& cfg, const World& world, std::uint64_t seed);

  void step(double t, double dt, const World& world, const CarView& car, const std::vector<Pedestrian>& others) override;
  void appendActive(std::vector<Pedestrian>* out) const override;

  std::size_t size() const { return agents_.size(); }
  std::size_t refusedMoves() const { return refused_; }  // moves stopped by the wall constraint
  std::size_t giveUps() const { return give_ups_; }       // goals given up by a held agent (patience)
  std::size_t carRefusedSteps() const { return car_refused_; }  // steps not taken into the car's body
  std::size_t carSlidSteps() const { return car_slid_; }  // of those, taken along the body instead

 private:
  struct Agent {
    Pedestrian p;
    Vec2 goal = Vec2::Zero();
    double v0 = 1.3;
    bool aggressive = false;
    bool crossing = false;  // current goal is a crossing in front of the car
    double held_s = 0.0;    // time spent held (patience)
  };
  Vec2 freePoint(const World& world);
  void newGoal(Agent& a, const World& world, const CarView* car, const Vec2* away_from = nullptr);

  SocialForceConfig cfg_;
  std::mt19937_64 rng_;
  std::vector<Agent> agents_;
  std::size_t refused_ = 0;
  std::size_t give_ups_ = 0;
  std::size_t car_refused_ = 0;
  std::size_t car_slid_ = 0;
};

}  // namespace bisnav::sim
