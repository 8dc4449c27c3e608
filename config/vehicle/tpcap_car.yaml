# The passenger car of the TPCAP parking benchmark (SOURCES.md §4b): an ordinary car (k = 0).
vehicle:
  name: tpcap_car
  wheelbase: 2.8
  track_width: 1.6
  coupling:
    type: linear
    k: 0.0
  limits:
    phi_max: 0.75
    phi_rate_max: 0.5
    v_max: 2.5
    v_reverse_max: 2.5
    a_max: 1.0
    j_max: 2.0
    a_lat_max: 1.5
  body:
    rear_overhang: 0.929
    front_overhang: 0.96
    width: 1.942
  laser: {x: 3.76, y: 0.0, theta: 0.0}
