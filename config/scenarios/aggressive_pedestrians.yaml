# 50 simulated pedestrians (social force) walking around the car park lanes; 30 % of them are
# "aggressive": they ignore the car and cross in front of it. The operator drives lane 1 and 2
# and yields to pedestrians in front. This is the realtime-factor benchmark scenario (50 pedestrians).
scenario:
  name: aggressive_pedestrians
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 300
  start: {x: 5, y: 9.5, theta_deg: 0}
  pedestrians:
    social:
      - {count: 50, region: [2, 6, 98, 30], speed: 1.3, speed_sigma: 0.2, aggressive_fraction: 0.3, radius: 0.25}
  driver:
    type: manual
    speed: 1.5
    yield_to_pedestrians: true
    route:
      - [5, 9.5]
      - [95, 9.5]
      - [95, 26.5]
      - [5, 26.5]
