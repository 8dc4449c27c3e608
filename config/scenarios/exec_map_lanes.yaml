# Map-building drive for the execution scenarios (issue 6): the operator drives lane 1 east, the
# east aisle north, lane 2 west and the west aisle back south to the start, while SLAM (GPF) and the
# obstacle map run on the simulated laser and odometry. The exec_* scenarios reference this file
# with `map_from:`; the autonomous driver runs it once and caches the map (see autonomous_driver.hpp).
#   bisnav sim run config/scenarios/exec_map_lanes.yaml --json --save-map /tmp/lanes.bnmap
scenario:
  name: exec_map_lanes
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 400
  control_period: 0.05
  start: {x: 5, y: 9.5, theta_deg: 0}
  laser: {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01}
  odometry: {wheel_speed_sigma: 0.02, scale_left: 1.002, scale_right: 0.998, steer_offset_deg: 0.02, steer_sigma_deg: 0.1}
  actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.005}
  driver:
    type: mapping
    speed: 1.5
    filter: gpf
    compare_ekf: false
    resolution: 0.1
    obstacle_range: 12
    map_name: lanes_1_2
    manual:
      speed: 1.5
      lookahead: 3.0
      route:
        - [5, 9.5]
        - [95, 9.5]
        - [95, 26.5]
        - [5, 26.5]
        - [5, 12.0]
