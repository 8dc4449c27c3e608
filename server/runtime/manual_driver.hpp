#pragma once
// The "manual" scenario driver: a scripted operator who drives a route of waypoints, as during map
// building (issue 3). The operator steers by sight, so it uses the TRUE pose from observeTruth()
// (a human sees the car park), never the odometry.
//
// Steering: pure pursuit on the flat output H (tech-notes §2.3: H's path has heading
// tau = theta + gamma(phi) and curvature kappa(phi)): the target point at lookahead distance l_d
// along the route gives kappa = 2 sin(alpha) / l_d, phi = phiFromKappa(kappa).
// Speed: min(route speed, waypoint speed limit, sqrt(a_lat_max / |kappa|), sqrt(2 a_max d_end)),
// and never above the vehicle's v_max. The route is driven forward only.
//
// YAML (driver block):
//   driver:
//     type: manual
//     speed: 1.0              # m/s, cruise (0, v_max]
//     lookahead: 3.0          # m, pure-pursuit lookahead (0.5 .. 20)
//     goal_tolerance: 0.5     # m, finished when H is this close to the last waypoint
//     loops: 1                # times the route is driven (closed routes: last -> first joins)
//     closed: false           # route returns to its first waypoint
//     route: [[x, y], [x, y, v_limit], ...]   # map frame, m (and m/s)
//     yield_to_pedestrians: false   # stop while a pedestrian is in the corridor ahead of the car
//     yield_distance: 3.0     # m beyond the front of the car (plus the braking distance)
//     yield_margin: 0.5       # m each side of the car's width
// Thread-safety: single thread (the runner).
#include <memory>
#include <vector>

#include "navigation/core/pose2.hpp"
#include "server/runtime/scenario_driver.hpp"

namespace bisnav {

struct ManualDriverConfig {
  struct Waypoint {
    Vec2 p = Vec2::Zero();
    double v_limit = 0.0;  // m/s, 0 = none
  };
  std::vector<Waypoint> route;  // >= 2 points
  double speed = 1.0;
  double lookahead = 3.0;
  double goal_tolerance = 0.5;
  int loops = 1;
  bool closed = false;
  bool yield_to_pedestrians = false;
  double yield_distance = 3.0;
  double yield_margin = 0.5;
};

// Reads the driver block (rejects unknown keys; errors name file:line and key). Throws ConfigError.
ManualDriverConfig parseManualDriverConfig(const YamlView& block);

class ManualDriver final : public ScenarioDriver {
 public:
  ManualDriver(ManualDriverConfig cfg, std::shared_ptr<const VehicleModel> model);

  Command tick(const DriverTickInput& in) override;
  bool finished() const override { return finished_; }
  void observeTruth(const DriverTruth& truth) override;
  void addMetrics(nlohmann::json& metrics) const override;
  void addTickLog(nlohmann::json& line) const override;

  // Route progress (m of polyline), for tests.
  double progress() const { return s_; }
  double routeLength() const { return cum_.empty() ? 0.0 : cum_.back(); }

 private:
  Vec2 pointAt(double s) const;
  double limitAt(double s) const;
  double project(const Vec2& p, double s_hint) const;

  ManualDriverConfig cfg_;
  std::shared_ptr<const VehicleModel> model_;
  std::vector<Vec2> pts_;          // unrolled polyline (loops and closure expanded)
  std::vector<double> v_limits_;   // per point (applies to the segment starting there)
  std::vector<double> cum_;        // cumulative arc length
  VehicleState truth_;
  bool have_truth_ = false;
  double s_ = 0.0;                 // progress along the route, m
  double last_kappa_ = 0.0;
  bool finished_ = false;
  double max_cross_track_ = 0.0;   // m, distance of H to the route
  std::vector<PedestrianTruth> peds_;
  bool yielding_ = false;
  double yield_time_ = 0.0;  // s
};

}  // namespace bisnav
