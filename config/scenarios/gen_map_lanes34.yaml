# Generality check (session 15), not one of issue 6's scenarios: the map-building drive of lanes 3 and 4 (y 43.5 and 60.5), a part
# of the car park none of the exec_* scenarios uses; map for gen_lanes34_students001.yaml.
scenario:
  name: gen_map_lanes34
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 400
  control_period: 0.05
  start: {x: 5, y: 43.5, theta_deg: 0}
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
    map_name: lanes_3_4
    manual:
      speed: 1.5
      lookahead: 3.0
      route:
        - [5, 43.5]
        - [95, 43.5]
        - [95, 60.5]
        - [5, 60.5]
        - [5, 46.0]
