#pragma once
// Landmark extraction from one laser scan (issue 4 §1; paper §2.1: the CyCab localises on
// retro-reflective cylinders placed in the car park).
//
//  * extractReflectors: beams brighter than `intensity_threshold` are clustered (consecutive bright
//    beams whose end points are closer than `cluster_gap_m`), and each cluster is fitted with a
//    circle of the KNOWN reflector radius (Gauss-Newton on sum(|p_i - c| - r)^2). The centre is
//    returned with its covariance (range noise propagated through the fit, floored).
//  * extractPoles: a shape-only detector for data without intensity (trees, posts): clusters of all
//    valid beams split at range jumps, circle fit with a free radius in [min, max], accepted only
//    when both neighbours of the cluster lie behind it (an isolated convex object, not a wall).
//
// Ambiguous clusters are rejected and counted, never guessed: a bright cluster wider than one
// reflector (two merged reflectors or a reflective strip), a fit whose RMS residual is too high, or
// a cluster touching a no-return beam on the side where it could be cut (possibly truncated).
//
// Frames: input beams in the laser frame; output centres in the VEHICLE frame (R), via
// scan.vehicle_from_laser. Units: m, rad. Pure and thread-safe (no state).
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "navigation/core/laser_scan.hpp"
#include "navigation/core/result.hpp"

namespace bisnav {

enum class LandmarkKind { kReflector, kPole };

struct ExtractedLandmark {
  Vec2 centre = Vec2::Zero();                       // m, vehicle frame
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity() * 1e-4;  // m^2, vehicle frame
  double radius = 0.0;                              // m (known radius for reflectors, fitted for poles)
  int beams = 0;                                    // beams in the cluster
  double fit_rms = 0.0;                             // m, RMS of |p - c| - r
  LandmarkKind kind = LandmarkKind::kReflector;
};

struct ExtractorOptions {
  double intensity_threshold = 0.8;  // [0,1], reflector beams are brighter
  double reflector_radius = 0.05;    // m, radius of the reflector cylinders
  double cluster_gap_m = 0.15;       // m, max distance between consecutive end points of one cluster
  double range_sigma = 0.01;         // m, 1-sigma range noise of the laser
  double max_fit_rms = 0.03;         // m, reject clusters fitting worse
  double min_sigma = 0.005;          // m, floor of the centre's 1-sigma per axis
  // Tangential quantisation sigma = min(half the beam spacing at the range, radius) / sqrt(3) (a beam
  // returns only within the radius of the centre); false = the former half beam spacing, unbounded.
  bool bound_quantisation_by_radius = true;
  // A single-beam reflector's centre is placed at the mean depth r pi/4 behind the hit (the beam
  // crosses the cylinder at a uniform offset in +-r), not at r (which biased far reflectors 1 cm
  // outwards); false = at r.
  bool single_beam_mean_depth = true;
  // Pole (shape-only) detector.
  int pole_min_beams = 4;
  double pole_min_radius = 0.04;     // m
  double pole_max_radius = 0.6;      // m
  double pole_depth_jump = 0.5;      // m, neighbours must lie at least this much further away
};

struct ExtractionStats {
  std::size_t beams = 0;
  std::size_t valid_beams = 0;
  std::size_t clusters = 0;           // candidate clusters examined
  std::size_t rejected_wide = 0;      // wider than one landmark (ambiguous)
  std::size_t rejected_fit = 0;       // circle fit residual too high or fit diverged
  std::size_t rejected_truncated = 0; // touches a no-return beam / the scan border
};

struct ExtractionResult {
  std::vector<ExtractedLandmark> landmarks;
  ExtractionStats stats;
};

// Errors: kInvalidArgument when intensities are missing or of the wrong size, or when the scan has
// zero valid beams (NaN / out of range everywhere) — the caller skips that scan and counts it.
Result<ExtractionResult> extractReflectors(const LaserScan& scan, const ExtractorOptions& opt = {});
Result<ExtractionResult> extractPoles(const LaserScan& scan, const ExtractorOptions& opt = {});

// Circle fit of known radius r to points seen from `viewpoint` (the centre lies on the far side).
// Returns false when it diverges. Exposed for tests.
bool fitCircleKnownRadius(const std::vector<Vec2>& pts, double r, const Vec2& viewpoint, Vec2& centre,
                          double& rms);
// Circle fit with free radius (algebraic init + Gauss-Newton). Exposed for tests.
bool fitCircleFree(const std::vector<Vec2>& pts, Vec2& centre, double& radius, double& rms);

}  // namespace bisnav
