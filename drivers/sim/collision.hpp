#pragma once
// Collision accounting (issue 3 §6): the car's exact footprint polygon against static obstacles
// (polygons, cylinders) and pedestrians (circles). A contact EVENT is counted once when a contact
// with one object begins (rising edge per object). It is "at fault" when the car moves
// (|v_F| > moving_speed, 0.05 m/s) at the start of the contact; a pedestrian walking into a
// stopped car is counted but not at fault. Tracks the minimum clearance (m, >= 0) to pedestrians and
// to static obstacles over the run (static clearance searched up to static_search m).
// Single-threaded.
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "drivers/sim/pedestrians.hpp"

namespace bisnav::sim {

struct CollisionEvent {
  double t = 0.0;
  std::string what;   // "static" | "pedestrian"
  int id = -1;        // pedestrian id, or obstacle index
  bool at_fault = false;
  double car_speed = 0.0;
};

class CollisionMonitor {
 public:
  explicit CollisionMonitor(double moving_speed = 0.05, double static_search = 5.0, double pedestrian_search = 30.0)
      : moving_speed_(moving_speed), static_search_(static_search), ped_search_(pedestrian_search) {}

  void update(double t, const std::vector<Vec2>& footprint, double car_speed, const World& world,
              const std::vector<Pedestrian>& pedestrians);

  int staticCollisions() const { return static_count_; }
  int staticAtFault() const { return static_fault_; }
  int pedestrianCollisions() const { return ped_count_; }
  int pedestrianAtFault() const { return ped_fault_; }
  // Minimum clearances so far; negative = never within the search range.
  double minPedestrianClearance() const { return min_ped_; }
  double minStaticClearance() const { return min_static_; }
  const std::vector<CollisionEvent>& events() const { return events_; }
  // Events begun in the last update().
  const std::vector<CollisionEvent>& newEvents() const { return new_events_; }

 private:
  double moving_speed_, static_search_, ped_search_;
  std::set<std::pair<int, int>> static_contacts_;  // (cylinder?1:0, index)
  std::set<int> ped_contacts_;
  int static_count_ = 0, static_fault_ = 0, ped_count_ = 0, ped_fault_ = 0;
  double min_ped_ = -1.0, min_static_ = -1.0;
  std::vector<CollisionEvent> events_, new_events_;
};

}  // namespace bisnav::sim
