# Issue 6: a blocked lane that forces a replan. The world has a van and a pallet across the south
# half of lane 1 at x = 47.5..52.5 (config/worlds/carpark_blocked.yaml) that the map (built on the
# unchanged car park) does not have: the plan runs into them, the avoidance stops the car, the
# replan monitor fires (blocked) and the new plan (map + recent scans) passes on the north side.
# Route: start (5, 9.5) heading east, goal (70, 9.5) heading east, lane 1.
scenario:
  name: exec_blocked_lane
  world: ../worlds/carpark_blocked.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 150
  control_period: 0.05
  start: {x: 5, y: 9.5, theta_deg: 0}
  laser: {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01}
  odometry: {wheel_speed_sigma: 0.02, scale_left: 1.002, scale_right: 0.998, steer_offset_deg: 0.02, steer_sigma_deg: 0.1}
  actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.005}
  driver:
    type: autonomous
    map_from: exec_map_lanes.yaml
    goal: {x: 70, y: 9.5, theta_deg: 0}
    goal_tolerance: {position: 0.3, heading_deg: 10}
    speed: 1.5
    localiser: slam
    filter: gpf
    prediction: true
    actuator_lag: {steer_s: 0.1, speed_s: 0.3}   # identified servo time constants (flat law steering / speed leads)
    planner: {budget_s: 5, safety_margin: 0.15, attempts: 3, replan_latency_s: 0.5}
