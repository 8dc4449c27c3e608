# Issue 6 integration test scenario (tests/integration/exec_mission_test.cpp): a whole mission in one
# run, short. Phase 1: the operator drives lane 1 from x = 5 to x = 12 while SLAM and the obstacle
# map run (mapping driver). Phase 2: the map is saved and reloaded, the planner plans from where the
# car stopped to the goal (x = 37, inside the mapped part of the lane) and the mission runner (SLAM localisation) drives there.
#   bisnav sim run config/scenarios/exec_short_mission.yaml --json
scenario:
  name: exec_short_mission
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 90
  control_period: 0.05
  start: {x: 5, y: 9.5, theta_deg: 0}
  laser: {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01}
  odometry: {wheel_speed_sigma: 0.02, scale_left: 1.002, scale_right: 0.998, steer_offset_deg: 0.02, steer_sigma_deg: 0.1}
  actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.005}
  driver:
    type: autonomous
    mapping:
      speed: 1.5
      filter: gpf
      compare_ekf: false
      resolution: 0.1
      obstacle_range: 12
      manual:
        speed: 1.5
        lookahead: 3.0
        route: [[5, 9.5], [12, 9.5]]
    goal: {x: 20, y: 9.5, theta_deg: 0}
    goal_tolerance: {position: 0.3, heading_deg: 10}
    speed: 1.5
    localiser: slam
    planner: {budget_s: 5, safety_margin: 0.15, attempts: 3, replan_latency_s: 0.5}
