#pragma once
// bisnavd's SLAM worker (issue 7 follow-up; paper §2.1-2.2, docs/map-building.md): runs the landmark
// SLAM (GPF by default) on its own thread so the control tick never waits for a filter update.
//
// Hand-off: the control thread calls post() once per tick with the odometry sample, its
// dead-reckoned pose (odometry frame) and the new scan if any. post() takes a short mutex, pushes
// into a bounded queue (oldest item dropped and counted when full) and returns. The worker predicts
// with the odometry increment, and on a scan extracts reflectors, moves them from the scan stamp to
// the tick's vehicle frame and updates the filter. It then publishes map_from_odom = slam_pose *
// odom_pose^-1: the control thread composes it with the current dead-reckoned pose (estimate()
// is a copy under a short mutex, no allocation), so odometry carries the pose between scans.
//
// Modes:
//  * mapping: startMapping(map_pose_now) resets the filter there (the map frame continues), the
//    obstacle map (ObstacleMap, OctoMap) gets every scan at the SLAM pose at the scan stamp;
//    finishMapping() drains the queue and returns the confirmed landmarks and the grid. Afterwards
//    the filter keeps localising on the new map.
//  * localisation: localise(map, pose) freezes the map (SlamMode::kLocalisation) and sets the pose.
//  * relocalise(): global correspondence matching of the next scan on the current map.
// Score: matched / observed reflectors of the last scan update times the filter's quality, 0 when
// no scan has been associated for score_timeout_s. initialized: the pose was set (start pose,
// initPosition) or a relocalisation succeeded, and the filter has not lost the map.
// Thread-safety: every public method may be called from any thread.
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>

#include "navigation/core/grid.hpp"
#include "navigation/core/laser_scan.hpp"
#include "navigation/core/odometry.hpp"
#include "navigation/core/result.hpp"
#include "navigation/slam/landmark_types.hpp"

namespace bisnav {

class VehicleModel;

struct SlamWorkerOptions {
  SlamFilterType filter = SlamFilterType::kGpf;
  double reflector_radius = 0.05;   // m
  double sensor_range_m = 25.0;     // m, landmarks beyond are not expected
  double map_resolution = 0.05;     // m, obstacle map
  double obstacle_range = 12.0;     // m, longer rays only free space up to here
  // m, free space along beams with no return (laser range_max exceeded): without it the lane
  // straight ahead, where the beams run out of range, stays unknown and the planner cannot use it.
  double no_return_free_m = 12.0;
  std::size_t queue_max = 64;       // ticks queued before the oldest is dropped
  double score_timeout_s = 1.0;     // s without an associated scan -> score 0
};

struct SlamEstimate {
  Pose2 map_from_odom;              // compose with the dead-reckoned odom_from_vehicle
  double score = 0.0;               // [0, 1]
  bool initialized = false;
  bool mapping = false;
  int landmarks = 0;                // in the filter's map
  std::uint64_t updates = 0;        // scan updates done
  std::uint64_t dropped = 0;        // queue items dropped
  double last_update_ms = 0.0;      // duration of the last scan update (worker)
};

struct MappingOutput {
  LandmarkMap landmarks;
  OccupancyGrid obstacles;
};

class SlamWorker {
 public:
  SlamWorker(std::shared_ptr<const VehicleModel> model, const SlamWorkerOptions& options, const Pose2& map_from_odom);
  ~SlamWorker();
  SlamWorker(const SlamWorker&) = delete;
  SlamWorker& operator=(const SlamWorker&) = delete;

  // Control thread, once per tick (non-blocking). t: s, control clock.
  void post(double t, const OdometrySample& odometry, const Pose2& odom_from_vehicle, std::shared_ptr<const LaserScan> scan);
  SlamEstimate estimate() const;

  void startMapping();
  Result<MappingOutput> finishMapping();  // waits for the queue (bounded 5 s)
  void abortMapping();
  // Localisation mode on `map`; map_pose: pose of R in the map now (nullopt: keep the estimate).
  void localise(const LandmarkMap& map, const std::optional<Pose2>& map_pose);
  // Sets the pose now (initPosition without relocalisation).
  void setPose(const Pose2& map_pose);
  // Global relocalisation on the next scan(s), waiting up to timeout_s. On success the pose is reset.
  Result<Pose2> relocalise(double timeout_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bisnav
