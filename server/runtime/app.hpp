#pragma once
// bisnavd's composition root (issue 7 item 1): builds the stack from a ServerConfig (simulator
// backend: sim::Simulation from the configured scenario), owns the threads and implements the
// ApiBackend the REST/WS layers talk to.
//
// Threads:
//  * control thread: fixed rate (control.period_s, sleep_until on steady_clock). Per tick it reads
//    the command slots (stop flag, teleop set-point + stamp, mission runner), decides the command
//    (dead-man: no teleop newer than teleop_deadman_s -> stop), steps the vehicle backend, feeds
//    the mapping worker, publishes one immutable TelemetryFrame and notifies the hub. No JSON, no
//    network, no lock held for longer than a pointer swap.
//  * planner worker: runs Planner::plan (cancellable) on the active map's distance field.
//  * mapping worker: inserts scans into the ObstacleMap during a mapping drive.
//  * io thread: one io_context for HTTP + WebSocket; an auth worker for Argon2id hashing.
// Shutdown (SIGINT/SIGTERM or requestStop): the control thread commands stop until the vehicle
// speed is ~0 (bounded 3 s), then the workers and the io_context stop.
#include <memory>
#include <string>

#include "navigation/core/result.hpp"
#include "server/runtime/server_config.hpp"

namespace bisnav {

class App {
 public:
  static Result<std::unique_ptr<App>> create(const ServerConfig& cfg);
  virtual ~App() = default;
  // Runs until requestStop() or a signal; returns the process exit code.
  virtual int run() = 0;
  virtual void requestStop() = 0;
};

// bisnavd --set-password <user> [--role r]: hashes a password (stdin) into the user file.
int setPasswordCommand(const ServerConfig& cfg, const std::string& user, const std::string& role);

}  // namespace bisnav
