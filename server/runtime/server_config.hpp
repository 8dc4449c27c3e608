#pragma once
// config/bisnavd.yaml -> ServerConfig (typed, validated; errors name file:line, key and range).
// Relative paths are resolved against the directory of the config file.
//
//   bisnavd:
//     http:    {address: 127.0.0.1, port: 8080, web_root: ../web/dist, max_connections: 64,
//               read_timeout_s: 10, idle_timeout_s: 30, upload_limit_mb: 32, ws_queue: 16,
//               allowed_origins: [http://localhost:8080], nice: 5}   # io + auth threads (without SCHED_FIFO)
//     auth:    {users_file: ../var/users.json, session_ttl_h: 8, login_max_failures: 5, login_window_s: 60}
//     control: {period_s: 0.05, teleop_deadman_s: 0.2, realtime_priority: 10}   # SCHED_FIFO, 0 = off
//     backend: {vehicle: sim|can, laser: sim|sick, scenario: scenarios/carpark_mapping_drive.yaml,
//               can: {interface: can0 | fd: N, wheels_timeout_s: 0.1, status_timeout_s: 0.5},
//               sick: {host: 192.168.0.1, port: 2111, scan_timeout_s: 0.5},
//               sick_rear: {host: 192.168.0.2, port: 2111, mount: {x: -0.35, y: 0, yaw_deg: 180}}}   # optional
//               (laser sim needs vehicle sim; the legacy `type: sim` means vehicle + laser sim)
//     maps:    {directory: ../var/maps}
//     planner: {budget_s: 2.0, nice: 10,
//               replan: {enabled: true, frozen_timeout_s: 8, blocked_timeout_s: 5, blocked_people_timeout_s: 15, deviation_max_m: 3,
//                        end_timeout_s: 2, cooldown_s: 3, people_margin_m: 1.0, max_reverse_m: 10,
//                        forward_search_iterations: 0}}
//     log:     {level: info}
#include <string>
#include <vector>

#include "navigation/avoidance/blind_zone_guard.hpp"
#include "navigation/control/replan_monitor.hpp"
#include "navigation/core/result.hpp"

namespace bisnav {

struct ServerConfig {
  std::string file;
  std::string address = "127.0.0.1";
  int port = 8080;
  std::string web_root;
  int max_connections = 64;
  int read_timeout_s = 10;
  int idle_timeout_s = 30;
  int upload_limit_mb = 32;
  int ws_queue = 16;
  std::vector<std::string> allowed_origins;
  std::string users_file;
  double session_ttl_h = 8.0;
  int login_max_failures = 5;
  int login_window_s = 60;
  double control_period_s = 0.05;
  double teleop_deadman_s = 0.2;
  // Execution (MissionRunner options): the steering and speed servos' time constants the flat law
  // leads (control.actuator_lag.steer_s / speed_s; < 0 = not given: the simulated servo's steer_tau /
  // speed_tau with vehicle: sim, 0 with vehicle: can), and the static-map relief of the avoidance
  // (control.static_relief).
  double steer_lag_s = -1.0;
  double speed_lag_s = -1.0;
  bool static_relief = true;
  bool crowd_detour = true;  // control.crowd_detour: replan round a crowd filling the path ahead (crowd_detour.hpp)
  bool crowd_creep = true;   // control.crowd_creep: creep forward among people when the sweep is free (crowd_creep.hpp)
  double crowd_reverse_speed = BlindZoneOptions{}.crowd_reverse_speed;  // control.crowd_reverse_speed: m/s, blind reverse cap among people (blind_zone_guard.hpp; 0 = none)
  int control_rt_priority = 10;  // SCHED_FIFO priority of the control thread; 0 = normal scheduling
  int io_nice = 5;               // nice of the networking (io) and auth threads when the control thread is not SCHED_FIFO
  int planner_nice = 10;         // nice of the planner worker
  std::string backend = "sim";       // name: "sim", "sim+sick", "can+sick"
  std::string vehicle = "sim";       // sim | can
  std::string laser = "sim";         // sim | sick
  std::string can_interface = "can0";
  int can_fd = -1;                   // >= 0: an inherited fd carrying struct can_frame (tests: a socketpair)
  double can_wheels_timeout_s = 0.1;
  double can_status_timeout_s = 0.5;
  std::string sick_host = "192.168.0.1";
  int sick_port = 2111;
  double laser_timeout_s = 0.5;
  // backend.sick_rear: a second SICK scanner watching behind the car (laser: sick only); its scans reach the
  // mission runner as the aux scan (MissionRunner::observeAuxScan: rear tracks, no blind-reverse cap), and a
  // configured one that falls silent is a stale input like the front one.
  bool sick_rear = false;
  std::string sick_rear_host;
  int sick_rear_port = 2111;
  double sick_rear_mount_x = 0.0, sick_rear_mount_y = 0.0, sick_rear_mount_yaw = 0.0;  // m, m, rad: the R frame of the car
  std::string scenario_file;
  std::string maps_dir;
  double planner_budget_s = 2.0;
  double planner_safety_margin_m = 0.15;  // extra clearance the planner keeps around the footprint
  bool replan_enabled = true;
  ReplanOptions replan;
  double replan_people_margin_m = 1.0;  // replans keep this from obstacles the stored map does not explain
  double replan_max_reverse_m = 10.0;   // longer reverse driving in a replan: forward-only / short back-out / refused (replan_planner.hpp)
  long replan_forward_search_iterations = 0;  // ReplanPolicy::forward_search_iterations (0: the planner's)
  std::string log_level = "info";
};

Result<ServerConfig> loadServerConfig(const std::string& path);

}  // namespace bisnav
