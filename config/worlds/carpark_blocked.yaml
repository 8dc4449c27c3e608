# The default car park (carpark.yaml) with lane 1 half blocked by a delivery van and a pallet
# (issue 6, exec_blocked_lane.yaml): NOT in the map built on carpark.yaml, so the planned path
# along the lane centre is blocked and the car must replan through the free north half.
# Otherwise identical to carpark.yaml (copied; keep in sync):
# Layout (map frame, metres, x east, y north):
#   building along the north edge (y >= 90, with a 2 m deep entrance recess at x 40..60);
#   kerbs on the south, west and east edges;
#   parking rows running east-west, cars parked nose-in (4.4 m x 1.8 m, 2.6 m slots), each row in two
#   halves x 11.0..44.8 and 55.2..89.0: row A (single, y 1..5.5), double rows B, C, D, E (9 m deep),
#   row F (single, y 81.5..86); some slots are empty;
#   lanes (8 m wide) between the rows at y centres 9.5, 26.5, 43.5, 60.5, 77.5; aisles west x 0..11,
#   middle x 44.8..55.2 and east x 89..100;
#   38 reflector beacons (r = 5 cm, on poles) at the row corners facing the lanes and on the building,
#   placed so that a 180-degree front laser sees >= 3 of them in the lanes (not everywhere: R37 at
#   (20, 89.7) on the building is hidden from the route by row F's cars); 12 trees.
world:
  name: carpark_blocked
  cell_size: 2.0
  polygons:
    - {kind: building, name: main_building, points: [[0, 90], [40, 90], [40, 88], [60, 88], [60, 90], [100, 90], [100, 100], [0, 100]]}
  rectangles:
    - {kind: kerb, name: south_kerb, centre: [50, -0.15], size: [100.6, 0.3]}
    - {kind: kerb, name: west_kerb, centre: [-0.15, 45], size: [90, 0.3], heading_deg: 90}
    - {kind: kerb, name: east_kerb, centre: [100.15, 45], size: [90, 0.3], heading_deg: 90}
    - {kind: car, name: blocking_van, centre: [50, 8.0], size: [5.0, 2.2], heading_deg: 0}
    - {kind: other, name: blocking_pallet, centre: [50, 10.3], size: [1.2, 0.6], heading_deg: 0}
  car_rows:
    - {name: A_w, start: [12.3, 3.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [2, 6]}
    - {name: A_e, start: [56.5, 3.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0, 1, 8]}
    - {name: B_s_w, start: [12.3, 15.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [5]}
    - {name: B_s_e, start: [56.5, 15.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0, 3, 8]}
    - {name: B_n_w, start: [12.3, 20.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [1]}
    - {name: B_n_e, start: [56.5, 20.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [1, 6]}
    - {name: C_s_w, start: [12.3, 32.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [1]}
    - {name: C_s_e, start: [56.5, 32.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0, 6, 9]}
    - {name: C_n_w, start: [12.3, 37.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [3]}
    - {name: C_n_e, start: [56.5, 37.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0, 9, 10]}
    - {name: D_s_w, start: [12.3, 49.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0, 6, 9]}
    - {name: D_s_e, start: [56.5, 49.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0]}
    - {name: D_n_w, start: [12.3, 54.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [2, 4, 6]}
    - {name: D_n_e, start: [56.5, 54.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [8]}
    - {name: E_s_w, start: [12.3, 66.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [9]}
    - {name: E_s_e, start: [56.5, 66.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [8, 10]}
    - {name: E_n_w, start: [12.3, 71.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [1]}
    - {name: E_n_e, start: [56.5, 71.25], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [3, 9, 10]}
    - {name: F_w, start: [12.3, 83.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [1, 8]}
    - {name: F_e, start: [56.5, 83.75], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8], car_heading_deg: 90, skip: [0, 1, 9]}
  cylinders:
    - {kind: tree, centre: [10.2, 18.0], radius: 0.4}
    - {kind: tree, centre: [89.8, 18.0], radius: 0.4}
    - {kind: tree, centre: [10.2, 35.0], radius: 0.4}
    - {kind: tree, centre: [89.8, 35.0], radius: 0.4}
    - {kind: tree, centre: [10.2, 52.0], radius: 0.4}
    - {kind: tree, centre: [89.8, 52.0], radius: 0.4}
    - {kind: tree, centre: [10.2, 69.0], radius: 0.4}
    - {kind: tree, centre: [89.8, 69.0], radius: 0.4}
    - {kind: tree, centre: [1.0, 20.0], radius: 0.35}
    - {kind: tree, centre: [1.0, 40.0], radius: 0.35}
    - {kind: tree, centre: [1.0, 60.0], radius: 0.35}
    - {kind: tree, centre: [1.0, 80.0], radius: 0.35}
  reflectors:
    - {name: R01, centre: [10.5, 5.8]}
    - {name: R02, centre: [45.3, 5.8]}
    - {name: R03, centre: [54.7, 5.8]}
    - {name: R04, centre: [89.5, 5.8]}
    - {name: R05, centre: [10.5, 13.2]}
    - {name: R06, centre: [10.5, 22.8]}
    - {name: R07, centre: [45.3, 13.2]}
    - {name: R08, centre: [45.3, 22.8]}
    - {name: R09, centre: [54.7, 13.2]}
    - {name: R10, centre: [54.7, 22.8]}
    - {name: R11, centre: [89.5, 13.2]}
    - {name: R12, centre: [89.5, 22.8]}
    - {name: R13, centre: [10.5, 30.2]}
    - {name: R14, centre: [10.5, 39.8]}
    - {name: R15, centre: [45.3, 30.2]}
    - {name: R16, centre: [45.3, 39.8]}
    - {name: R17, centre: [54.7, 30.2]}
    - {name: R18, centre: [54.7, 39.8]}
    - {name: R19, centre: [89.5, 30.2]}
    - {name: R20, centre: [89.5, 39.8]}
    - {name: R21, centre: [10.5, 47.2]}
    - {name: R22, centre: [10.5, 56.8]}
    - {name: R23, centre: [45.3, 47.2]}
    - {name: R24, centre: [45.3, 56.8]}
    - {name: R25, centre: [54.7, 47.2]}
    - {name: R26, centre: [54.7, 56.8]}
    - {name: R27, centre: [89.5, 47.2]}
    - {name: R28, centre: [89.5, 56.8]}
    - {name: R29, centre: [10.5, 64.2]}
    - {name: R30, centre: [10.5, 73.8]}
    - {name: R31, centre: [45.3, 64.2]}
    - {name: R32, centre: [45.3, 73.8]}
    - {name: R33, centre: [54.7, 64.2]}
    - {name: R34, centre: [54.7, 73.8]}
    - {name: R35, centre: [89.5, 64.2]}
    - {name: R36, centre: [89.5, 73.8]}
    - {name: R37, centre: [20.0, 89.7]}
    - {name: R38, centre: [80.0, 89.7]}
