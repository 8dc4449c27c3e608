# The browser end-to-end tests' world (tests/e2e, bisnavd backend sim): the default car park.
# The suite maps lane 1 by joystick: from the start (5, 9.5) forward to x = 33, then in reverse back to
# x ~ 16 (docs/ui.md); then, after t = 120 s of simulated time, it sends the car forward to (39, 9.5).
#
# Deterministic interference on that mission (pedestrians.scripted, drivers/sim/pedestrians_scripted.hpp;
# session 7, docs/ui.md "How the interference is made deterministic"): a group of five waits in a column
# (0.95 m apart) in the empty parking slot of row A at x = 27.9 (between the parked cars). When the car's
# footprint comes within 11 m of the lane centre in front of the slot, but not before t = 120 s (so the
# mapping drive, which passes there earlier, does not set it off; the car waits at x <= 16 for the start,
# so the group sets off at t = 120 or as soon as the mission starts), the group walks out (1.8 m/s, ~2.5 s)
# and STANDS as a slanted wall from the south half of the lane to 0.85 m north of its centre line: (26.7,
# 6.75), (27.0, 7.65), (27.3, 8.55), (27.6, 9.45), (27.9, 10.35), 0.95 m apart (0.45 m gaps: the 1.2 m car
# does not fit), the south end nearer to the car. The only way on is the gap on the north side
# (y 10.6 .. 13.55). The car meets a standing wall (the group has stood for >= 3 s when the car gets there,
# whenever it starts), and because the wall's nearer end is to its right, the avoidance steers it left
# while it still rolls: its heading leaves the flat law's domain (15°) at ~0.5 m/s and keeps turning
# (to 30° about 1 s later with the domain widened, `bisnav sim run`): TTB / frozen nominal every run,
# never a wait in flat mode. After 30 s the group walks back into the slot (the lane is free again for
# the later steps).
# Background life, away from the mapped lane: ordinary (non-aggressive) walkers in lane 2 and in the
# east half of lane 1, so the map view shows tracked pedestrians without making the suite random.
scenario:
  name: e2e_carpark_crowd
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 3600
  start: {x: 5, y: 9.5, theta_deg: 0}
  pedestrians:
    scripted:
      - {start: [27.9, 6.20], waypoints: [[27.9, 10.35, 30], [27.9, 6.20]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 11.0, not_before: 120}}
      - {start: [27.9, 5.25], waypoints: [[27.6, 9.45, 30], [27.9, 5.25]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 11.0, not_before: 120}}
      - {start: [27.9, 4.30], waypoints: [[27.3, 8.55, 30], [27.9, 4.30]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 11.0, not_before: 120}}
      - {start: [27.9, 3.35], waypoints: [[27.0, 7.65, 30], [27.9, 3.35]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 11.0, not_before: 120}}
      - {start: [27.9, 2.40], waypoints: [[26.7, 6.75, 30], [27.9, 2.40]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 11.0, not_before: 120}}
    social:
      - {count: 10, region: [2, 23.5, 98, 29.5], speed: 1.2, speed_sigma: 0.2, aggressive_fraction: 0.0, radius: 0.25}
      - {count: 5, region: [56, 7, 98, 12], speed: 1.2, speed_sigma: 0.2, aggressive_fraction: 0.0, radius: 0.25}
  driver:
    type: manual
    speed: 1.0
    route:
      - [5, 9.5]
      - [30, 9.5]
