# Map-building drive around the default car park: the operator drives the CyCab through every
# lane (serpentine), down the middle aisle and back to the start, so the loop closes.
# No pedestrians. ~620 m at up to 1.5 m/s.
scenario:
  name: carpark_mapping_drive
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
    type: manual
    speed: 1.5
    lookahead: 3.0
    route:
      - [5, 9.5]
      - [95, 9.5]
      - [95, 26.5]
      - [5, 26.5]
      - [5, 43.5]
      - [95, 43.5]
      - [95, 60.5]
      - [5, 60.5]
      - [5, 77.5]
      - [50, 77.5]
      - [50, 9.5]
      - [8, 9.5]
