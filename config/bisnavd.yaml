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
    allowed_origins: [http://localhost:8080, http://127.0.0.1:8080, http://localhost:5173]
  auth:
    users_file: ../var/bisnavd/users.json
    session_ttl_h: 8
    login_max_failures: 5
    login_window_s: 60
  control:
    period_s: 0.05
    teleop_deadman_s: 0.2
  backend:
    type: sim
    scenario: scenarios/carpark_mapping_drive.yaml   # world, vehicle, start pose, sensors (its driver block is ignored)
  maps:
    directory: ../var/bisnavd/maps
  planner:
    budget_s: 2.0
  log:
    level: info
