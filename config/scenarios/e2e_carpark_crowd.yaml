# The browser end-to-end tests' world (tests/e2e, bisnavd backend sim): the default car park.
# The suite maps lane 1 by joystick: from the start (5, 9.5) forward to x = 33, then in reverse back to
# x ~ 16 (docs/ui.md); then, after t = 120 s of simulated time, it sends the car forward to (39, 9.5).
#
# Deterministic interference on that mission (pedestrians.scripted, drivers/sim/pedestrians_scripted.hpp):
# a group of five waits in a column (0.95 m apart) in the empty parking slot of row A at x = 27.9
# (between the parked cars, the first one at the lane edge). When the car's footprint comes within
# 5 m of the lane centre in front of the slot, but not before t = 120 s (so the mapping drive, which
# passes there earlier, does not set it off), the group walks out briskly (1.8 m/s) and lines up
# across the whole lane (1.5 m apart, y 6.5 .. 12.5: no gap the car fits through), stands for 1.5 s,
# then walks on to the far kerb. The car has to brake for it (avoidance), the nominal point runs on,
# and the multiplexer leaves the flat law (TTB / frozen nominal); then the lane is clear and the car
# catches up and arrives ~11 m past the slot.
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
      - {start: [27.9, 6.20], waypoints: [[27.9, 12.5, 1.5], [28.5, 13.1]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 5.0, not_before: 120}}
      - {start: [27.9, 5.25], waypoints: [[27.9, 11.0, 1.5], [29.1, 13.1]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 5.0, not_before: 120}}
      - {start: [27.9, 4.30], waypoints: [[27.9, 9.5, 1.5], [29.7, 13.1]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 5.0, not_before: 120}}
      - {start: [27.9, 3.35], waypoints: [[27.9, 8.0, 1.5], [30.3, 13.1]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 5.0, not_before: 120}}
      - {start: [27.9, 2.40], waypoints: [[27.9, 6.5, 1.5], [30.9, 13.1]], speed: 1.8, radius: 0.25,
         trigger: {point: [27.9, 9.5], within: 5.0, not_before: 120}}
    social:
      - {count: 10, region: [2, 23.5, 98, 29.5], speed: 1.2, speed_sigma: 0.2, aggressive_fraction: 0.0, radius: 0.25}
      - {count: 5, region: [56, 7, 98, 12], speed: 1.2, speed_sigma: 0.2, aggressive_fraction: 0.0, radius: 0.25}
  driver:
    type: manual
    speed: 1.0
    route:
      - [5, 9.5]
      - [30, 9.5]
