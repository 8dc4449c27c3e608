# Generality check (session 15): an ordinary front-steered car (k = 0: no rear steering) of the
# CyCab's size, front steering limit 0.5 rad.
vehicle:
  name: gen_front_steer
  wheelbase: 1.2          # m, L = |RF| [measure]
  track_width: 0.9        # m, rear wheel track, for odometry [measure]
  coupling:
    type: linear          # phi_rear = k * phi; or `table` with rows [phi, phi_rear] (calibrated curve)
    k: 0.0                # -1 symmetric (dual steering), 0 ordinary car; range [-1, 1)
  limits:
    phi_max: 0.5          # rad, front steering limit (28.6 deg)
    phi_rate_max: 0.6     # rad/s
    v_max: 2.0            # m/s forward (autonomous mode)
    v_reverse_max: 1.0    # m/s reverse
    a_max: 0.8            # m/s^2
    j_max: 2.0            # m/s^3
    a_lat_max: 1.0        # m/s^2
  body:                   # footprint rectangle: 1.9 m x 1.2 m [measure]
    rear_overhang: 0.35   # m behind R
    front_overhang: 0.35  # m ahead of F
    width: 1.2            # m
  laser: {x: 1.55, y: 0.0, theta: 0.0}   # SICK on the front bumper, body frame of R
