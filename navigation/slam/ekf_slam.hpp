#pragma once
// EKF-SLAM baseline (issue 4 §2): joint Gaussian over the vehicle pose and every landmark,
// state [x y theta l1x l1y ...] in the map frame. Prediction with the odometry increment,
// Cartesian observation model z = R(theta)^T (l - p) in the vehicle frame, batch update per scan.
// Association: the same correspondence-graph matching as the GPF (correspondence.hpp) with the
// marginal landmark covariances, so both filters see the same data-association rules. Localisation
// mode updates the pose only (landmark rows of the gain are zeroed). Tentative landmarks are pruned
// like in the GPF (rows/columns removed). Not thread-safe.
#include <vector>

#include <Eigen/Core>

#include "navigation/slam/landmark_slam.hpp"

namespace bisnav {

class EkfSlam final : public LandmarkSlam {
 public:
  explicit EkfSlam(SlamOptions options = {});

  std::string name() const override { return "ekf"; }
  void reset(const Pose2& map_from_vehicle) override;
  void predict(const Pose2& delta, const Eigen::Matrix3d& cov) override;
  SlamUpdateInfo update(const std::vector<LandmarkObservation>& obs) override;
  Pose2 pose() const override { return {x_(0), x_(1), x_(2)}; }
  Eigen::Matrix3d poseCovariance() const override { return P_.topLeftCorner<3, 3>(); }
  void setPose(const Pose2& p, const Eigen::Matrix3d& cov) override;
  LandmarkMap map() const override;
  void loadMap(const LandmarkMap& map) override;

 private:
  struct Meta {
    int id = 0;
    int seen = 0;
    int missed = 0;
    bool confirmed = false;
  };
  int indexOf(int id) const;
  void addLandmark(int id, const Vec2& z, const Eigen::Matrix2d& cov_z);
  void removeLandmark(int k);

  SlamOptions opt_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  std::vector<Meta> meta_;
  int next_id_ = 0;
};

}  // namespace bisnav
