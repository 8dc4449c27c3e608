# A drive through replayed real crowds: UCY "zara01" (Zara shop front, 148 pedestrians, 0.4 s per
# 10 frames) placed on the middle-aisle crossing of lanes 2 and 3, and UCY "students001" (University,
# 415 pedestrians) on the west half of lane 3, time-scaled 1:1. Replayed pedestrians do not react to
# the car; the operator yields to pedestrians in front of the car.
scenario:
  name: crowd_eth_replay
  world: ../worlds/carpark.yaml
  vehicle: ../vehicle/cycab.yaml
  seed: 1
  duration: 400
  start: {x: 5, y: 26.5, theta_deg: 0}
  pedestrians:
    replay:
      - {format: eth_ucy, file: ../../../shared/data/eth_ucy_trajectron/crowds_zara01.txt, seconds_per_frame: 0.04,
         offset: [42.5, 28.5], rotation_deg: 0, time_offset: 0, time_scale: 1.0, radius: 0.25}
      - {format: eth_ucy, file: ../../../shared/data/eth_ucy_trajectron/students001.txt, seconds_per_frame: 0.04,
         offset: [14, 36], rotation_deg: 0, time_offset: -20, time_scale: 1.0, radius: 0.25}
  driver:
    type: manual
    speed: 1.2
    yield_to_pedestrians: true
    route:
      - [5, 26.5]
      - [95, 26.5]
      - [95, 43.5]
      - [5, 43.5]
