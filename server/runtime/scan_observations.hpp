#pragma once
// Reflectors extracted from one scan -> SLAM observations in the vehicle frame NOW: each centre and
// covariance is moved by now_from_stamp (the odometry since the scan's stamp), and 1e-4 m^2 is added
// to the covariance for the odometry since the stamp and the cylinder model. Shared by the mapping
// scenario driver, the SLAM localiser and bisnavd's SLAM worker.
#include <cmath>
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/perception/landmark_extractor.hpp"
#include "navigation/slam/landmark_types.hpp"

namespace bisnav {

inline void appendObservations(const std::vector<ExtractedLandmark>& landmarks, const Pose2& now_from_stamp,
                               std::vector<LandmarkObservation>& out) {
  const double c = std::cos(now_from_stamp.theta), s = std::sin(now_from_stamp.theta);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  for (const auto& l : landmarks) {
    Eigen::Matrix2d cov = R * l.covariance * R.transpose();
    cov.diagonal().array() += 1e-4;
    out.push_back({now_from_stamp * l.centre, cov, -1});
  }
}

}  // namespace bisnav
