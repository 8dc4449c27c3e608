# Generality check (session 15): a longer bi-steerable car with partial rear steering (k = -0.5),
# not the CyCab: wheelbase 1.6 m, width 1.4 m, front steering limit 0.30 rad.
vehicle:
  name: gen_cycab_long
  wheelbase: 1.6          # m, L = |RF| [measure]
  track_width: 1.1        # m, rear wheel track, for odometry
  coupling:
    type: linear          # phi_rear = k * phi; or `table` with rows [phi, phi_rear] (calibrated curve)
    k: -0.5               # -1 symmetric (dual steering), 0 ordinary car; range [-1, 1)
  limits:
    phi_max: 0.30         # rad, front steering limit (17.2 deg)
    phi_rate_max: 0.6     # rad/s
    v_max: 2.0            # m/s forward (autonomous mode)
    v_reverse_max: 1.0    # m/s reverse
    a_max: 0.8            # m/s^2
    j_max: 2.0            # m/s^3
    a_lat_max: 1.0        # m/s^2
  body:                   # footprint rectangle: 2.3 m x 1.4 m
    rear_overhang: 0.35   # m behind R
    front_overhang: 0.35  # m ahead of F
    width: 1.4            # m
  laser: {x: 1.95, y: 0.0, theta: 0.0}   # on the front bumper (L + front overhang), body frame of R
