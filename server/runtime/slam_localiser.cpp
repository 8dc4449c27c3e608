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

Pose2 SlamLocaliser::odomAt(double t) const {
  if (hist_n_ == 0) return own_odom_;
  auto at = [&](std::size_t k) -> const std::pair<double, Pose2>& {  // k = 0 oldest
    return history_[(hist_head_ + kHistory - hist_n_ + k) % kHistory];
  };
  if (t <= at(0).first) return at(0).second;
  for (std::size_t k = 1; k < hist_n_; ++k) {
    if (at(k).first >= t) {
      const auto& [t0, p0] = at(k - 1);
      const auto& [t1, p1] = at(k);
      const double a = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
      const Pose2 rel = p0.inverse() * p1;
      return p0 * Pose2{a * rel.x, a * rel.y, a * rel.theta};
    }
  }
  return own_odom_;
}

void SlamLocaliser::correct(double t, const OdometrySample& odometry, const OdometryPose& odometry_pose,
                            const LaserScan* scan) {
  const auto w0 = std::chrono::steady_clock::now();
  odo_.add(odometry);
  Eigen::Matrix3d q;
  const Pose2 d = odo_.take(&q);
  own_odom_ = own_odom_ * d;
  history_[hist_head_] = {t, own_odom_};
  hist_head_ = (hist_head_ + 1) % kHistory;
  if (hist_n_ < kHistory) ++hist_n_;
  slam_->predict(d, q);
  if (scan) {
    ++scans_;
    const Pose2 now_from_stamp = own_odom_.inverse() * odomAt(scan->stamp);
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
