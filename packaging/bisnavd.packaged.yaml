# bisnavd on a vehicle PC (installed by the Debian package as /etc/bisnav/bisnavd.yaml).
bisnavd:
  http:
    address: 0.0.0.0
    port: 8080
    web_root: /usr/share/bisnav/web
    max_connections: 64
    read_timeout_s: 10
    idle_timeout_s: 30
    upload_limit_mb: 32
    ws_queue: 16
    allowed_origins: [http://localhost:8080, http://127.0.0.1:8080]
  auth:
    users_file: /var/lib/bisnav/users.json
    session_ttl_h: 8
    login_max_failures: 5
    login_window_s: 60
  control:
    period_s: 0.05
    teleop_deadman_s: 0.2
  backend:
    type: sim
    scenario: /usr/share/bisnav/config/scenarios/carpark_mapping_drive.yaml
  maps:
    directory: /var/lib/bisnav/maps
  planner:
    budget_s: 2.0
  log:
    level: info
