# The browser end-to-end tests' world (tests/e2e): the default car park with a dense crowd in lane 1
# around the start, most of them "aggressive" (they cross in front of the car), so that every short
# mission the suite drives meets pedestrians and the multiplexer leaves the flat law.
scenario:
  name: e2e_carpark_crowd
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 3600
  start: {x: 5, y: 9.5, theta_deg: 0}
  pedestrians:
    social:
      - {count: 14, region: [3, 7, 40, 12], speed: 1.0, speed_sigma: 0.2, aggressive_fraction: 0.7, radius: 0.25}
      - {count: 20, region: [2, 6, 98, 30], speed: 1.3, speed_sigma: 0.2, aggressive_fraction: 0.3, radius: 0.25}
  driver:
    type: manual
    speed: 1.0
    route:
      - [5, 9.5]
      - [30, 9.5]
