# Generality check (session 15), not one of issue 6's scenarios: exec_static.yaml with an ordinary front-steered car (gen_front_steer.yaml).
scenario:
  name: gen_static_front_steer
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/gen_front_steer.yaml
  seed: 1
  duration: 240
  control_period: 0.05
  start: {x: 5, y: 9.5, theta_deg: 0}
  laser: {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01}
  odometry: {wheel_speed_sigma: 0.02, scale_left: 1.002, scale_right: 0.998, steer_offset_deg: 0.02, steer_sigma_deg: 0.1}
  actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.005}
  driver:
    type: autonomous
    map_from: exec_map_lanes.yaml
    goal: {x: 70, y: 26.5, theta_deg: 180}
    goal_tolerance: {position: 0.3, heading_deg: 10}
    speed: 1.5
    localiser: slam
    filter: gpf
    prediction: true
    actuator_lag: {steer_s: 0.1, speed_s: 0.3}   # identified servo time constants (flat law steering / speed leads)
    planner: {budget_s: 5, safety_margin: 0.15, attempts: 3, replan_latency_s: 0.5}
