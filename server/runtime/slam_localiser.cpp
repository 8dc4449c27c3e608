// SLAM localiser adapter (see slam_localiser.hpp). The scan handling mirrors the mapping driver
// (mapping_driver.cpp): observations are moved from the scan stamp to the current vehicle frame with
// the odometry increment since the stamp.
#include "server/runtime/slam_localiser.hpp"

#include <chrono>
#include <cmath>
#include <vector>

#include "navigation/kinematics/vehicle_model.hpp"
#include "server/runtime/scan_observations.hpp"

namespace bisnav {

SlamLocaliser::SlamLocaliser(std::shared_ptr<const VehicleModel> model, const LandmarkMap& map,
                             const Pose2& start_in_map, const SlamLocaliserOptions& options)
    : odo_(model->wheelbase(), [model](double phi) { return model->rearSteer(phi); }) {
  SlamOptions so;
  so.sensor_range_m = options.sensor_range_m;
  slam_ = makeLandmarkSlam(options.filter, so);
  slam_->reset(start_in_map);
  slam_->loadMap(map);
  slam_->setMode(SlamMode::kLocalisation);
  extract_.reflector_radius = options.reflector_radius;
  name_ = "slam_" + slam_->name();
  map_from_odom_ = start_in_map;  // odometry frame = the vehicle frame at start
}

void SlamLocaliser::correct(double t, const OdometrySample& odometry, const OdometryPose& odometry_pose,
                            const LaserScan* scan) {
  const auto w0 = std::chrono::steady_clock::now();
  odo_.add(odometry);
  Eigen::Matrix3d q;
  const Pose2 d = odo_.take(&q);
  own_odom_ = own_odom_ * d;
  history_.push(t, own_odom_);
  slam_->predict(d, q);
  if (scan) {
    ++scans_;
    const Pose2 now_from_stamp = own_odom_.inverse() * history_.at(scan->stamp).value_or(own_odom_);
    auto ex = extractReflectors(*scan, extract_);
    if (!ex.ok()) {
      ++scans_skipped_;
    } else {
      std::vector<LandmarkObservation> obs;
      obs.reserve(ex->landmarks.size());
      appendObservations(ex->landmarks, now_from_stamp, obs);
      const SlamUpdateInfo info = slam_->update(obs);
      last_matched_ = static_cast<std::size_t>(info.matched);
    }
  }
  // The runner's odometry pose and the filter's pose describe the same instant.
  map_from_odom_ = slam_->pose() * odometry_pose.odom_from_vehicle.inverse();
  last_correction_us_ = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - w0).count();
}

}  // namespace bisnav
