#pragma once
// 2-D rigid fits used by the GPF (tech-notes §5 step 5) and by the evaluation.
// Pure functions, thread-safe.
#include <vector>

#include <Eigen/Core>

#include "navigation/core/pose2.hpp"

namespace bisnav {

// Closed-form weighted Procrustes (no scale): the pose T minimising sum w_i |T * z_i - x_i|^2.
// z in the moving frame, x in the fixed frame. Requires z.size() == x.size() >= 1 (a single point
// gives a pure translation with theta = 0... prefer >= 2). Weights default to 1.
Pose2 procrustes(const std::vector<Vec2>& z, const std::vector<Vec2>& x, const std::vector<double>& w = {});

// Pose from matched points with full covariances and an optional Gaussian prior on the pose:
// minimise sum (T z_i - x_i)^T W_i (T z_i - x_i) + (T - prior)^T prior_info (T - prior) by Gauss-Newton
// from `initial`. W_i = inverse of (R cov_z_i R^T + cov_x_i). Returns the pose and writes its
// covariance (inverse Hessian) when `cov_out` is non-null. [DESIGN] extension of §5 step 5 so that
// 1-2 landmarks in view (Victoria Park) still correct the odometry.
struct PointMatch {
  Vec2 z;                 // vehicle frame
  Eigen::Matrix2d cov_z;
  Vec2 x;                 // map frame
  Eigen::Matrix2d cov_x;
};
Pose2 fitPose(const std::vector<PointMatch>& matches, const Pose2& initial, const Pose2* prior,
              const Eigen::Matrix3d* prior_cov, Eigen::Matrix3d* cov_out, int iterations = 5);

}  // namespace bisnav
