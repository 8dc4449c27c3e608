#pragma once
// config/bisnavd.yaml -> ServerConfig (typed, validated; errors name file:line, key and range).
// Relative paths are resolved against the directory of the config file.
//
//   bisnavd:
//     http:    {address: 127.0.0.1, port: 8080, web_root: ../web/dist, max_connections: 64,
//               read_timeout_s: 10, idle_timeout_s: 30, upload_limit_mb: 32, ws_queue: 16,
//               allowed_origins: [http://localhost:8080]}
//     auth:    {users_file: ../var/users.json, session_ttl_h: 8, login_max_failures: 5, login_window_s: 60}
//     control: {period_s: 0.05, teleop_deadman_s: 0.2}
//     backend: {type: sim, scenario: scenarios/carpark_mapping_drive.yaml}
//     maps:    {directory: ../var/maps}
//     planner: {budget_s: 2.0}
//     log:     {level: info}
#include <string>
#include <vector>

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
  std::string backend = "sim";
  std::string scenario_file;
  std::string maps_dir;
  double planner_budget_s = 2.0;
  std::string log_level = "info";
};

Result<ServerConfig> loadServerConfig(const std::string& path);

}  // namespace bisnav
