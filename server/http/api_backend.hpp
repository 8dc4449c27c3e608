#pragma once
// What the REST and WebSocket layers need from the navigation stack. The composition root
// (server/runtime/app) implements ApiBackend; unit tests use a fake. The HTTP/WS code never
// touches the control loop directly: reads are immutable snapshots, commands go through the
// backend's bounded command queue, planning runs on the planner worker (completion callback).
//
// Thread-safety: every method may be called from the io thread concurrently with the control
// thread; implementations synchronise internally and never block on the control tick. Done
// callbacks may run on any thread (the caller posts back to its own strand).
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "navigation/core/command.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"
#include "navigation/mission/mission_workflow.hpp"

namespace bisnav::http {

struct StatusError {
  std::string type;         // e.g. "staleLaser"
  std::string level;        // "WARNING" | "FATAL"
  std::string description;
};

struct PedestrianView {
  int id = 0;
  double x = 0, y = 0, vx = 0, vy = 0;  // map frame, m and m/s
};

// The fused avoidance distribution of one tick (MissionRunner's display grid, row-major v x phi).
struct AvoidanceView {
  int v_cells = 0, phi_cells = 0;
  double v_min = 0, v_max = 0, phi_min = 0, phi_max = 0;  // m/s, rad: cell-centre ranges
  std::vector<float> values;
  Command desired;  // the law's command
  Command fused;    // after the avoidance
};

// One control tick, immutable once published (shared by all readers).
struct TelemetryFrame {
  std::uint64_t seq = 0;
  double t = 0.0;                   // s since start (control clock)
  Pose2 pose;                       // R in the map frame (localisation estimate)
  double v = 0.0;                   // m/s, signed speed of F
  double omega = 0.0;               // rad/s
  double phi_front = 0.0, phi_rear = 0.0;  // rad, measured
  Command command;                  // last command sent to the vehicle port
  std::string control_mode = "idle";  // idle|manual|flat|ttb|frozen|stop
  double mode_since = 0.0;
  std::string mode_reason;
  std::optional<Pose2> nominal;
  bool position_initialized = false;
  double localization_score = 0.0;
  std::string map_id;
  bool estop = false;
  bool field_violation = false;
  std::optional<std::array<double, 8>> sectors;  // m, nearest obstacle per sector
  std::vector<PedestrianView> pedestrians;
  std::shared_ptr<const LaserScan> scan;         // newest scan (may be the previous tick's)
  bool scan_is_new = false;
  std::optional<Command> planned;                // the control law's command (before avoidance + limiter)
  std::shared_ptr<const AvoidanceView> avoidance; // null unless requested (WS topic avoidance) and executing
  std::vector<StatusError> errors;
  double tick_ms = 0.0;
  double period_ms = 50.0;
  std::uint64_t missed_ticks = 0;
  std::uint64_t mission_revision = 0;           // MissionWorkflow revision at this tick
};

struct PathSummary {
  std::string path_id;
  double length = 0.0;         // m
  double duration = 0.0;       // s
  int cusps = 0;
  double planning_time = 0.0;  // s
  std::uint64_t seed = 0;
  std::vector<std::array<double, 4>> points;  // x, y, theta, v
};

// The newest replan of the executing mission (MissionRunner's ReplanMonitor -> planner worker).
struct ReplanInfo {
  std::uint64_t sequence = 0;  // 1, 2, ... per mission
  std::string reason;          // frozen_too_long | blocked | deviation | end_not_reached | crowd_ahead
  std::string status;          // planning | switched | failed | dropped
  double t = 0.0;              // s (uptime) of the request
  double planning_time = 0.0;  // s
  std::string path_id;         // the new path when switched
  std::string message;         // planner message when failed / dropped
  double people_margin = 0.0;  // m, clearance kept from unexplained obstacles (people) by the last attempt
};

struct MissionView {
  mission::MissionSnapshot snapshot;
  std::vector<std::string> allowed;
  std::shared_ptr<const PathSummary> path;  // the proposed / executing path, may be null
  std::uint64_t replans = 0;                // replan requests of the current mission
  std::optional<ReplanInfo> last_replan;
};

class ApiBackend {
 public:
  using MissionDone = std::function<void(Result<MissionView>)>;
  virtual ~ApiBackend() = default;

  virtual std::string backendName() const = 0;  // "sim", "can"
  virtual double uptime() const = 0;            // s
  virtual std::shared_ptr<const TelemetryFrame> telemetry() const = 0;  // null before the first tick
  virtual MissionView mission() const = 0;
  virtual nlohmann::json factsheet() const = 0;

  // Maps (JSON MapInfo shapes of docs/api.md; ids already checked with isSafeId).
  virtual Result<nlohmann::json> listMaps() = 0;
  virtual Result<nlohmann::json> mapInfo(const std::string& id) = 0;
  virtual Result<std::string> mapArchive(const std::string& id) = 0;
  // Obstacle grid + landmark positions of a stored map (mapGridJson shape, map_grid_json.hpp);
  // kNotFound for an unknown id. Reads the map store only (called on an HTTP thread).
  virtual Result<nlohmann::json> mapGrid(const std::string& id) = 0;
  virtual Result<nlohmann::json> uploadMap(const std::string& id, const std::string& bytes) = 0;
  virtual Result<MissionView> activateMap(const std::string& id) = 0;
  virtual Status deleteMap(const std::string& id) = 0;

  // Workflow. Every call either performs its MissionWorkflow event or returns its error unchanged.
  virtual Result<MissionView> startMapping() = 0;
  // Saves the map under map_id (save) or discards it; returns the new MapInfo in `map` when saved.
  virtual Result<MissionView> stopMapping(const std::string& map_id, bool save, nlohmann::json* map) = 0;
  virtual void planMission(const Pose2& goal, std::optional<std::uint64_t> seed, MissionDone done) = 0;
  virtual void searchAgain(std::optional<std::uint64_t> seed, MissionDone done) = 0;
  virtual Result<MissionView> accept() = 0;
  virtual Result<MissionView> start() = 0;
  virtual Result<MissionView> pause() = 0;
  virtual Result<MissionView> resume() = 0;
  virtual Result<MissionView> cancel() = 0;
  // Stop: always accepted; the stop command reaches the vehicle port on the next tick.
  virtual Status stop(const std::string& reason) = 0;
  virtual Status initPosition(const Pose2& pose, const std::optional<std::string>& map_id) = 0;
  // Manual drive set-point; the control thread applies the dead-man (no fresh call -> stop).
  virtual Status teleop(double v, double phi) = 0;

  // Extra Prometheus lines (tick-time summary, mode, ...).
  virtual std::string metricsText() const = 0;
};

}  // namespace bisnav::http
