# Generality check (session 15), not one of issue 6's scenarios: the held-out DUT campus crowd (pedestrians among ordinary cars,
# 13 people, an 11 s clip looped) across lane 1 (x 33..53); route and map as exec_crowd_zara01.yaml.
scenario:
  name: gen_dut_intersection
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 240
  control_period: 0.05
  start: {x: 5, y: 9.5, theta_deg: 0}
  laser: {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01}
  odometry: {wheel_speed_sigma: 0.02, scale_left: 1.002, scale_right: 0.998, steer_offset_deg: 0.02, steer_sigma_deg: 0.1}
  actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.005}
  pedestrians:
    replay:
      - {format: vci_csv, file: ../../../shared/data/dut_vehicle_crowd/intersection_01_traj_ped_filtered.csv, fps: 23.98, offset: [30, 0], rotation_deg: 0, time_offset: 0, time_scale: 1.0, radius: 0.25, loop: true}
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
