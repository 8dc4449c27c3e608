# bisnavd — the onboard server (docs/api.md). Relative paths are relative to this file.
# Default: the simulated car park; UI and API on http://localhost:8080.
bisnavd:
  http:
    address: 127.0.0.1
    port: 8080
    web_root: ../web/dist            # vite build output; a placeholder page is served without it
    max_connections: 64
    read_timeout_s: 10
    idle_timeout_s: 30
    upload_limit_mb: 32
    ws_queue: 16                     # messages per WebSocket client before old telemetry is dropped
    nice: 5                          # io + auth threads below the control thread when it cannot run SCHED_FIFO
    allowed_origins: [http://localhost:8080, http://127.0.0.1:8080, http://localhost:5173]
  auth:
    users_file: ../var/bisnavd/users.json
    session_ttl_h: 8
    login_max_failures: 5
    login_window_s: 60
  control:
    period_s: 0.05
    teleop_deadman_s: 0.2
    realtime_priority: 10            # SCHED_FIFO priority of the control thread (0 = off; falls back with a log line)
    # actuator_lag: {steer_s: 0.1, speed_s: 0.3}   # servo time constants the flat law leads (default: the simulator's steer_tau / speed_tau; 0 with can)
    static_relief: true              # avoidance: returns the stored map explains count farther while on the plan (docs/execution.md)
    crowd_detour: true               # replan round a crowd that fills the path ahead (needs static_relief; docs/execution.md "Session 11")
    crowd_creep: true                # creep forward among people when the swept footprint is free (needs static_relief; "Session 15")
    crowd_reverse_speed: 0.3         # m/s, reverse no faster while people were seen lately (front laser only; 0 = no cap; "Session 16")
  backend:
    vehicle: sim                     # sim | can   (can: drivers/can CanVehicle, docs/can.md)
    laser: sim                       # sim | sick  (sim needs vehicle: sim; sick: drivers/laser SickLaser, docs/laser.md)
    scenario: scenarios/carpark_mapping_drive.yaml   # vehicle geometry + limits; for sim also world, start pose, sensors
    can: {interface: can0, wheels_timeout_s: 0.1, status_timeout_s: 0.5}   # or fd: N (an inherited socket, tests)
    sick: {host: 192.168.0.1, port: 2111, scan_timeout_s: 0.5}
    # sick_rear: {host: 192.168.0.2, port: 2111, mount: {x: -0.35, y: 0, yaw_deg: 180}}   # optional second scanner behind the car (laser: sick)
  maps:
    directory: ../var/bisnavd/maps
  planner:
    budget_s: 2.0
    safety_margin_m: 0.15            # clearance the planner keeps beyond the footprint
    nice: 10                         # the planner worker runs below the control thread
    replan:                          # MissionRunner ReplanMonitor triggers -> the planner worker
      enabled: true
      frozen_timeout_s: 8
      blocked_timeout_s: 5
      blocked_people_timeout_s: 15   # blocked while pedestrians are near: wait longer before replanning (a crowd opens)
      deviation_max_m: 3
      end_timeout_s: 2
      cooldown_s: 3
      people_margin_m: 1.0           # replans keep obstacles the stored map does not explain (people) this far (docs/bisnavd.md)
      max_reverse_m: 10              # a replan reversing farther (front laser only): forward-only or a short back-out, else refused (docs/bisnavd.md)
  log:
    level: info
