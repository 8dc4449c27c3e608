// Rigid fits (see rigid_fit.hpp).
#include "navigation/slam/rigid_fit.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace bisnav {

Pose2 procrustes(const std::vector<Vec2>& z, const std::vector<Vec2>& x, const std::vector<double>& w) {
  const std::size_t n = z.size();
  if (n == 0 || x.size() != n) return {};
  double W = 0.0;
  Vec2 zc = Vec2::Zero(), xc = Vec2::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    W += wi;
    zc += wi * z[i];
    xc += wi * x[i];
  }
  if (!(W > 0)) return {};
  zc /= W;
  xc /= W;
  double s = 0.0, c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double wi = w.empty() ? 1.0 : w[i];
    const Vec2 a = z[i] - zc, b = x[i] - xc;
    c += wi * a.dot(b);
    s += wi * (a.x() * b.y() - a.y() * b.x());
  }
  const double th = (n >= 2) ? std::atan2(s, c) : 0.0;
  const double C = std::cos(th), S = std::sin(th);
  return {xc.x() - (C * zc.x() - S * zc.y()), xc.y() - (S * zc.x() + C * zc.y()), th};
}

Pose2 fitPose(const std::vector<PointMatch>& m, const Pose2& initial, const Pose2* prior,
              const Eigen::Matrix3d* prior_cov, Eigen::Matrix3d* cov_out, int iterations) {
  Pose2 T = initial;
  Eigen::Matrix3d prior_info = Eigen::Matrix3d::Zero();
  if (prior && prior_cov) prior_info = prior_cov->inverse();
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity() * 1e-9;
  for (int it = 0; it < iterations; ++it) {
    H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    const double c = std::cos(T.theta), s = std::sin(T.theta);
    Eigen::Matrix2d R;
    R << c, -s, s, c;
    for (const auto& pm : m) {
      const Vec2 r = T * pm.z - pm.x;
      const Eigen::Matrix2d S = R * pm.cov_z * R.transpose() + pm.cov_x;
      const Eigen::Matrix2d Wi = S.inverse();
      Eigen::Matrix<double, 2, 3> J;
      J << 1, 0, -s * pm.z.x() - c * pm.z.y(), 0, 1, c * pm.z.x() - s * pm.z.y();
      H += J.transpose() * Wi * J;
      g += J.transpose() * Wi * r;
    }
    if (prior && prior_cov) {
      const Eigen::Vector3d e(T.x - prior->x, T.y - prior->y, angleDiff(T.theta, prior->theta));
      H += prior_info;
      g += prior_info * e;
    }
    H.diagonal().array() += 1e-12;
    const Eigen::Vector3d dx = -H.ldlt().solve(g);
    if (!dx.allFinite()) break;
    T.x += dx(0);
    T.y += dx(1);
    T.theta = wrapAngle(T.theta + dx(2));
    if (dx.head<2>().norm() < 1e-7 && std::abs(dx(2)) < 1e-8) break;
  }
  if (cov_out) *cov_out = H.inverse();
  return T;
}

}  // namespace bisnav
