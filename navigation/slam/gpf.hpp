#pragma once
// Geometric Projection Filter SLAM (paper §2.1; implementable reconstruction in tech-notes §5,
// verified by design/verify/gpf.py). [DESIGN] where noted.
//
// State: landmark coordinates X (map frame) that are kept consistent with a set of pose-invariant
// quantities, each filtered by its own scalar Kalman filter with no robot-state coupling:
//   * d_ab   distance between two co-observed landmarks;
//   * a_abc  oriented angle at a from b to c (b < c), innovations wrapped;
//   measurement variance [DESIGN] g_a^T C_a g_a + g_b^T C_b g_b (+ g_c^T C_c g_c): the scan's
//   observation covariances through the quantity's gradient (options.directional_variance; the
//   isotropic s_a^2 + s_b^2 of the reconstruction mis-weights a far reflector's tangential error).
// Pairs and triplets are restricted to each landmark's nearest co-observed neighbours in the scan
// (options.neighbours_pairs / neighbours_triplets) to bound the O(n^3) growth (§5 step 3).
// After the scalar updates, X is projected onto the consistent manifold by Levenberg-Marquardt over
// the landmarks seen in this scan (the others held fixed, which fixes the gauge; when none are
// fixed, a weighted Procrustes re-anchors on the previous map, §5 step 4). [DESIGN] additions:
// * the filtered means are NOT overwritten with the projected values (options.
//   overwrite_projected_means restores the literal step 4): they are the measurement information
//   the projection fits, so a re-observation keeps pulling the map;
// * the in-view projection also fits each landmark's sighting prior (options.sighting_prior:
//   information-weighted mean of its map-frame sightings), which fixes the directions the
//   co-observed geometry leaves free at the best sightings instead of the first one;
// * optionally (options.global_iterations, off by default) damped Gauss-Newton iterations over
//   the whole constraint graph per update (gpf_global.cpp).
// The robot pose comes from the matched landmarks by a weighted rigid
// fit (§5 step 5), [DESIGN] extended with the odometry prediction as a Gaussian prior so that 1-2
// landmarks in view still correct it. Data association: correspondence-graph maximum clique
// (correspondence.hpp). New landmarks start tentative; a tentative landmark that is missed
// options.prune_misses times while in view is pruned with its constraints.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "navigation/slam/landmark_slam.hpp"

namespace bisnav {

class GeometricProjectionFilter final : public LandmarkSlam {
 public:
  explicit GeometricProjectionFilter(SlamOptions options = {});

  std::string name() const override { return "gpf"; }
  void reset(const Pose2& map_from_vehicle) override;
  void predict(const Pose2& delta, const Eigen::Matrix3d& cov) override;
  SlamUpdateInfo update(const std::vector<LandmarkObservation>& obs) override;
  Pose2 pose() const override { return pose_; }
  Eigen::Matrix3d poseCovariance() const override { return cov_; }
  void setPose(const Pose2& p, const Eigen::Matrix3d& cov) override {
    pose_ = p;
    cov_ = cov;
  }
  LandmarkMap map() const override;
  // Replaces the map; the pair and triplet constraints are rebuilt from its geometry and
  // covariances (nearest neighbours within sensor_range_m), so mapping can continue on it.
  void loadMap(const LandmarkMap& map) override;

  // Introspection for tests and benchmarks.
  std::size_t pairCount() const { return pairs_.size(); }
  std::size_t tripletCount() const { return triplets_.size(); }
  // Max |normalised residual| of all constraints at the current X (0 = perfectly consistent).
  double maxResidual() const;

 private:
  struct Landmark {
    int id = 0;
    Vec2 p = Vec2::Zero();
    double obs_var_sum = 0.0;  // sum of the per-axis observation variances (for the map covariance)
    int seen = 0;
    int missed = 0;
    bool confirmed = false;
    bool alive = true;
    std::vector<std::uint32_t> constraints;  // indices into cons_
    Eigen::Matrix2d s_info = Eigen::Matrix2d::Zero();  // sum of the sightings' information
    Vec2 s_vec = Vec2::Zero();                          // sum of information * sighting
    int s_n = 0;                                        // sightings fused
  };

  struct Constraint {
    int a = 0, b = 0, c = -1;  // landmark slots (c = -1 for a distance)
    double m = 0.0, v = 0.0;   // filtered mean and variance
    bool alive = true;
  };

  int slotOf(int id) const;
  int addLandmark(int id, const Vec2& p, double var);
  void removeLandmark(int slot);
  // Fuses the map-frame sighting pose_ * z (covariance: observation + pose) into l's sighting prior.
  void fuseSighting(Landmark& l, const LandmarkObservation& z);
  void filterConstraints(const std::vector<int>& slots, const std::vector<LandmarkObservation>& obs,
                         const std::vector<int>& obs_of_slot);
  void project(const std::vector<int>& slots);
  // Damped Gauss-Newton on every constrained landmark (gpf_global.cpp).
  void relaxGlobal(int iterations);
  // Residual of constraint c at the current X (m or rad); d r / d p of a, b, c into grad if non-null.
  double residual(const Constraint& c, Vec2* grad) const;
  std::uint32_t newConstraint(int a, int b, int c, double m, double v);
  void rebuildConstraints();
  void kalman(std::uint32_t ci, double z, double r, bool angle);
  double landmarkVar(const Landmark& l) const;
  std::vector<MapLandmark> candidates(std::vector<int>& slot_of_candidate) const;

  SlamOptions opt_;
  Pose2 pose_;
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  std::vector<Landmark> lms_;
  std::unordered_map<int, int> slot_of_id_;
  std::vector<Constraint> cons_;
  std::unordered_map<std::uint64_t, std::uint32_t> pairs_;     // key(a,b) -> constraint
  std::unordered_map<std::uint64_t, std::uint32_t> triplets_;  // key(a,b,c) -> constraint
  std::vector<std::uint32_t> free_cons_;
  int next_id_ = 0;
  double global_lambda_ = 1e-4;  // Levenberg-Marquardt damping of relaxGlobal, kept across updates
};

}  // namespace bisnav
