#pragma once
// Collision accounting (issue 3 §6, at-fault rule revised in issue 6): the car's exact footprint
// polygon against static obstacles (polygons, cylinders) and pedestrians (circles). A contact
// EVENT is counted once when a contact with one object begins (rising edge per object).
//
// At fault (pedestrians): the CAR's motion closed the gap. At the start of the contact, q is the
// point of the footprint boundary nearest to the pedestrian's centre c and n the unit contact
// normal from the car towards the pedestrian ((c - q)/|c - q|; the outward normal of the nearest
// edge when c is already inside the footprint). The velocity u_q of the car's body at q is the
// rigid motion of the footprint between the previous update and this one (exact for any
// kinematics: bi-steering, reverse, the rear corner swinging out in a turn). The contact is at
// fault when u_q . n > closing_speed (0.05 m/s by default): the car drove its footprint into
// the pedestrian. A pedestrian walking into the side of a car driving straight (u_q parallel to
// the side, u_q . n = 0) or into a stopped car is counted but not at fault. Without a previous
// footprint (the very first update) the closing speed is taken as |car_speed| (conservative).
// The former rule (car |v_F| > moving_speed at contact start, whatever the geometry) is kept as
// the separate figure pedestrianWhileMoving() so nothing is hidden.
// Static obstacles do not move: a static contact is at fault when the car moves (|v_F| >
// moving_speed) at its start.
//
// Tracks the minimum clearance (m, >= 0) to pedestrians and to static obstacles over the run
// (static clearance searched up to static_search m). Single-threaded.
#include <map>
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
  double car_speed = 0.0;             // m/s, signed v_F at contact start
  bool while_moving = false;          // |car_speed| > moving_speed (the former at-fault rule)
  double car_closing_speed = 0.0;     // m/s, u_q . n (pedestrians; > 0 = the car moved towards it)
  double pedestrian_closing_speed = 0.0;  // m/s, -v_ped . n (> 0 = the pedestrian moved towards the car)
  Vec2 contact_point = Vec2::Zero();  // q, map frame
  Vec2 normal = Vec2::Zero();         // n, car -> pedestrian
  double pedestrian_present_s = -1.0; // s the pedestrian had been in the world (pedestrians; see pedestrianAtFaultFresh)
  // Pedestrians: when he (re)appeared, his distance to the footprint (m, >= 0) and the car's |v_F| (m/s);
  // within_stopping = the car could not have stopped before the contact (see pedestrianAtFaultWithinStopping).
  double appeared_distance_m = -1.0;
  double appeared_car_speed = 0.0;
  bool within_stopping = false;
  // Pedestrians: s since a laser beam last returned from him (since he (re)appeared; markObserved), -1 =
  // never (see pedestrianAtFaultUnseen).
  double observed_before_s = -1.0;
};

// Contact geometry of a pedestrian circle and the car footprint: nearest boundary point and the
// normal from the car towards the centre (see the header comment).
struct ContactGeometry {
  Vec2 point = Vec2::Zero();
  Vec2 normal = Vec2::Zero();
};
ContactGeometry contactGeometry(const std::vector<Vec2>& footprint, const Vec2& centre);

// Velocity (m/s) of the body point q (on the current footprint) under the rigid motion that maps
// the previous footprint onto the current one in dt seconds (same vertex order, >= 2 vertices).
Vec2 footprintPointVelocity(const std::vector<Vec2>& previous, const std::vector<Vec2>& current, const Vec2& q,
                            double dt);

class CollisionMonitor {
 public:
  explicit CollisionMonitor(double moving_speed = 0.05, double static_search = 5.0, double pedestrian_search = 30.0,
                            double closing_speed = 0.05)
      : moving_speed_(moving_speed),
        static_search_(static_search),
        ped_search_(pedestrian_search),
        closing_speed_(closing_speed) {}

  // footprint: the car's polygon at time t (same vertex order every call); car_speed: signed v_F.
  void update(double t, const std::vector<Vec2>& footprint, double car_speed, const World& world,
              const std::vector<Pedestrian>& pedestrians);

  int staticCollisions() const { return static_count_; }
  int staticAtFault() const { return static_fault_; }
  int pedestrianCollisions() const { return ped_count_; }
  int pedestrianAtFault() const { return ped_fault_; }
  int pedestrianWhileMoving() const { return ped_moving_; }  // the former rule, for comparison
  // Diagnosis (session 5), not a different rule: at-fault contacts with a pedestrian who had been in the
  // world for less than fresh_s (default 2 s ~ the car's stopping time from 1.5 m/s) when the contact began.
  // A replayed pedestrian appears where his recorded track starts (or restarts: loop, or a jump of more
  // than 0.5 m between two updates), which can be next to the car; no controller can stop for someone
  // who materialises inside its stopping distance.
  int pedestrianAtFaultFresh() const { return ped_fault_fresh_; }
  void setFreshSeconds(double s) { fresh_s_ = s; }
  // Diagnosis, not a different rule: at-fault contacts with a pedestrian who (re)appeared INSIDE the car's
  // stopping envelope, i.e. both (a) his distance to the footprint when he appeared was at most the
  // braking distance v_a^2 / (2 a) from the car's speed v_a then, and (b) the contact began less than the
  // braking time v_a / a after he appeared. Braking at the vehicle's limit a from the very instant he
  // appeared (no sensing delay at all) the car could not have been at rest before the contact: no
  // controller avoids such a contact. Conservative: his own walking towards the car is ignored, so
  // someone who appears beyond the braking distance and walks into a braking car is NOT in this class.
  // a = setStoppingDecel (the vehicle's a_max: the drive saturates there); 0 = off (count 0).
  int pedestrianAtFaultWithinStopping() const { return ped_fault_stopping_; }
  void setStoppingDecel(double a) { stopping_decel_ = a; }
  // Diagnosis (session 17), not a different rule: at-fault contacts with a pedestrian from whom no beam of
  // any of the car's lasers returned between his (re)appearance and the contact (ground truth: the
  // simulated lasers report whom they hit, markObserved). Nothing the car senses ever showed him: a
  // replayed walker who materialised behind the car and caught up with its side, say.
  int pedestrianAtFaultUnseen() const { return ped_fault_unseen_; }
  // The pedestrians a laser's beams returned from in a scan at time t (after the update() of that tick).
  void markObserved(const std::vector<int>& ids, double t);
  // Minimum clearances so far; negative = never within the search range.
  double minPedestrianClearance() const { return min_ped_; }
  double minStaticClearance() const { return min_static_; }
  const std::vector<CollisionEvent>& events() const { return events_; }
  // Events begun in the last update().
  const std::vector<CollisionEvent>& newEvents() const { return new_events_; }

 private:
  double moving_speed_, static_search_, ped_search_, closing_speed_;
  std::set<std::pair<int, int>> static_contacts_;  // (cylinder?1:0, index)
  std::set<int> ped_contacts_;
  int static_count_ = 0, static_fault_ = 0, ped_count_ = 0, ped_fault_ = 0, ped_moving_ = 0, ped_fault_fresh_ = 0;
  int ped_fault_stopping_ = 0, ped_fault_unseen_ = 0;
  double stopping_decel_ = 0.0;
  double fresh_s_ = 2.0;
  struct Seen {
    double appeared = 0.0, last_t = 0.0;
    Vec2 last = Vec2::Zero();
    double appeared_distance = -1.0, appeared_speed = 0.0;  // at (re)appearance: to the footprint (m), car |v_F|
    double observed = -1.0;  // last laser return from him since the (re)appearance, -1 = none
  };
  std::map<int, Seen> seen_;  // per pedestrian id: when it (re)appeared
  double min_ped_ = -1.0, min_static_ = -1.0;
  std::vector<CollisionEvent> events_, new_events_;
  std::vector<Vec2> prev_footprint_;
  double prev_t_ = 0.0;
};

}  // namespace bisnav::sim
