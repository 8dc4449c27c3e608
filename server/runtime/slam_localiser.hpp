#pragma once
// SLAM localiser adapter for the MissionRunner (issue 6 item 6; paper §2.1-2.2): the GPF (or the
// EKF baseline) in LOCALISATION mode on a saved landmark map, with odometry prediction at the
// control rate between the 140 ms scans.
//
// Split in two so that the control tick stays allocation-free:
//   * correct(...)  the filter work: odometry increment -> predict(); on a new scan, reflector
//                   extraction, motion compensation from the scan stamp to now, update(). It
//                   ALLOCATES (extractor and filter use std::vector) and is therefore called OUTSIDE
//                   MissionRunner::tick — by the simulator driver just before the tick (sequential,
//                   deterministic), by a server on its own worker. Its duration is reported apart
//                   (last_correction_us).
//   * update(...)   the Localiser port inside the tick: map_from_odom (set by the last correct())
//                   composed with the current dead-reckoned pose. No allocation, no filter work.
// Frames: map frame = the saved map's frame; poses of R. Thread-safety: one owner thread.
#include <memory>
#include <string>

#include "navigation/core/laser_scan.hpp"
#include "navigation/core/odometry.hpp"
#include "navigation/perception/landmark_extractor.hpp"
#include "navigation/slam/landmark_slam.hpp"
#include "navigation/slam/odometry_prediction.hpp"
#include "server/runtime/mission_runner.hpp"
#include "server/runtime/odometry_history.hpp"

namespace bisnav {

class VehicleModel;

struct SlamLocaliserOptions {
  SlamFilterType filter = SlamFilterType::kGpf;
  double reflector_radius = 0.05;  // m, known reflector radius (extractor)
  double sensor_range_m = 25.0;
};

class SlamLocaliser final : public Localiser {
 public:
  // start_in_map: the pose of R in the map frame at the current odometry pose `odom_now`.
  SlamLocaliser(std::shared_ptr<const VehicleModel> model, const LandmarkMap& map, const Pose2& start_in_map,
                const SlamLocaliserOptions& options = {});
  const char* name() const override { return name_.c_str(); }

  // Filter work for this tick (see the header comment). t: time of the tick (s).
  void correct(double t, const OdometrySample& odometry, const OdometryPose& odometry_pose, const LaserScan* scan);
  Pose2 update(const OdometrySample&, const OdometryPose& p, const LaserScan*) override {
    return map_from_odom_ * p.odom_from_vehicle;
  }

  Pose2 pose() const { return slam_->pose(); }
  double lastCorrectionUs() const { return last_correction_us_; }
  std::size_t scans() const { return scans_; }
  std::size_t scansSkipped() const { return scans_skipped_; }
  std::size_t lastMatched() const { return last_matched_; }

 private:
  std::string name_;
  std::unique_ptr<LandmarkSlam> slam_;
  OdometryIntegrator odo_;
  ExtractorOptions extract_;
  Pose2 own_odom_;                       // own integration of the samples (for the history)
  Pose2 map_from_odom_;
  OdometryHistory history_;              // own odometry poses of the last ticks
  double last_correction_us_ = 0.0;
  std::size_t scans_ = 0, scans_skipped_ = 0, last_matched_ = 0;
};

}  // namespace bisnav
