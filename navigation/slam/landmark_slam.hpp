#pragma once
// One interface for landmark SLAM (issue 4 §2): the Geometric Projection Filter of the paper
// (gpf.hpp, tech-notes §5) and an EKF-SLAM baseline (ekf_slam.hpp) behind the same calls, so a run
// can drive both side by side.
//
// Per control tick: predict(delta, cov) with the odometry increment; per scan: update(obs).
// Mapping mode adds and refines landmarks; localisation mode freezes the map. relocalise() finds an
// unknown pose on the current map by global correspondence matching and, on success, resets the pose.
// Frames: the map frame is fixed by reset(initial) (default: the vehicle frame at the first scan).
// Not thread-safe: one owner (the control thread or a replay).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"
#include "navigation/slam/correspondence.hpp"
#include "navigation/slam/landmark_types.hpp"

namespace bisnav {

struct SlamOptions {
  AssociationOptions association;
  bool use_ids = false;        // trust LandmarkObservation::id for association (known-id data)
  int confirm_after = 3;       // a landmark is confirmed after this many sightings
  int prune_misses = 5;        // a tentative landmark missed this many times in view is removed
  double sensor_range_m = 30;  // landmarks beyond are not "expected" (for pruning)
  double sensor_fov_rad = 3.2; // total field of view, centred on the vehicle x axis
  double new_landmark_clearance_m = 0.5;  // no new landmark this close to an existing one
  // GPF only.
  int neighbours_pairs = 8;    // co-observed pair filters per landmark (nearest in the scan)
  int neighbours_triplets = 4; // triplets (angle at i) among this many nearest neighbours
  int projection_iterations = 10;
  // Map correction over the WHOLE landmark graph (gpf_global.cpp): this many damped Gauss-Newton
  // iterations per mapping update on all constrained landmarks, warm-started from the current map,
  // so a loop closure's correction spreads over the loop within a few scans (0 = off: only the
  // landmarks in view are projected, the rest of the map keeps its first-pass drift).
  int global_iterations = 0;
  // true = the paper reconstruction's step 4 literally: the constraint means are overwritten with the
  // projected geometry. That freezes the map once the variances are small (see docs/map-building.md,
  // fourth pass); false keeps the filtered means as the measurement information of the projection.
  bool overwrite_projected_means = false;
  // Sighting prior (gpf.cpp, gpf_projection.cpp): each landmark keeps the information-weighted mean
  // of its map-frame sightings (pose * z, covariance = rotated observation covariance + the pose
  // covariance of that scan through the Jacobian of pose * z); the in-view projection adds it as a
  // prior with sighting_prior_weight x the information of ONE average sighting (consecutive
  // sightings share the pose error, so their information is not summed; 0.25 measured better than
  // 1 and 4 on carpark_slam_mapping seeds 1-5 and Victoria Park, docs/map-building.md). It fixes the directions the co-observed geometry
  // leaves free (1-2 landmarks in view) at the best sightings instead of at the first one.
  bool sighting_prior = true;
  double sighting_prior_weight = 0.25;  // the prior's information = weight x one average sighting's
  double min_triplet_arm_m = 0.5;
  // Measurement variance of a scan's distance / angle (filterConstraints): true = the observation
  // covariances through the quantity's gradient (g_a^T C_a g_a + ...), so a long-range reflector's
  // large tangential error (range x beam spacing) counts fully when it lies across the pair, and its
  // small range error when it lies along it; false = the former isotropic 0.5 trace(C) per landmark,
  // which halves the tangential variance of a single-beam far reflector (docs/map-building.md, session 5).
  bool directional_variance = true;
  // Map landmark covariance floor (m, 1-sigma).
  double landmark_sigma_floor = 0.003;
};

class LandmarkSlam {
 public:
  virtual ~LandmarkSlam() = default;
  virtual std::string name() const = 0;

  // Start over with an empty map at `map_from_vehicle` (exactly known).
  virtual void reset(const Pose2& map_from_vehicle) = 0;
  // Odometry increment (vehicle frame of the previous pose) and its covariance.
  virtual void predict(const Pose2& delta, const Eigen::Matrix3d& cov) = 0;
  // Landmarks of one scan (vehicle frame at the current, predicted pose).
  virtual SlamUpdateInfo update(const std::vector<LandmarkObservation>& obs) = 0;

  virtual Pose2 pose() const = 0;
  virtual Eigen::Matrix3d poseCovariance() const = 0;
  virtual void setPose(const Pose2& map_from_vehicle, const Eigen::Matrix3d& cov) = 0;
  // Confirmed landmarks (tentative ones are not part of the map).
  virtual LandmarkMap map() const = 0;
  // Replace the map (e.g. a saved one); the pose is kept.
  virtual void loadMap(const LandmarkMap& map) = 0;

  void setMode(SlamMode m) { mode_ = m; }
  SlamMode mode() const { return mode_; }
  double lastQuality() const { return last_quality_; }

  // Global relocalisation on the current map; on success the pose is reset to the result.
  Result<Relocalisation> relocalise(const std::vector<LandmarkObservation>& obs);

 protected:
  SlamMode mode_ = SlamMode::kMapping;
  double last_quality_ = 0.0;
  AssociationOptions reloc_options_;
};

std::unique_ptr<LandmarkSlam> makeLandmarkSlam(SlamFilterType type, const SlamOptions& options = {});
Result<SlamFilterType> parseSlamFilterType(const std::string& name);  // "gpf" | "ekf"

}  // namespace bisnav
