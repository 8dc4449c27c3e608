# Issue 4 target run: a ~10-minute mapping drive of the default car park. The operator drives the
# route of carpark_mapping_drive.yaml at 0.95 m/s (>= 600 s) while SLAM (GPF, EKF side by side) and the
# obstacle map run on the simulated laser and odometry only.
#   bisnav sim run config/scenarios/carpark_slam_mapping.yaml --json [--save-map /tmp/carpark.bnmap]
scenario:
  name: carpark_slam_mapping
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 900
  control_period: 0.05
  start: {x: 5, y: 9.5, theta_deg: 0}
  laser: {beams: 361, fov_deg: 180, range_max: 50, period: 0.14, range_sigma: 0.01}
  odometry: {wheel_speed_sigma: 0.02, scale_left: 1.002, scale_right: 0.998, steer_offset_deg: 0.02, steer_sigma_deg: 0.1}
  actuators: {speed_tau: 0.3, steer_tau: 0.1, slip_sigma: 0.005}
  driver:
    type: mapping
    route_from: carpark_mapping_drive.yaml
    speed: 0.95
    filter: gpf
    compare_ekf: true
    resolution: 0.05
    obstacle_range: 12
    map_name: carpark
