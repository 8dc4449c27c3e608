// EKF-SLAM baseline (see ekf_slam.hpp).
#include "navigation/slam/ekf_slam.hpp"

#include <cmath>

#include <Eigen/Dense>

#include "navigation/slam/gpf.hpp"

namespace bisnav {

EkfSlam::EkfSlam(SlamOptions options) : opt_(std::move(options)) {
  reloc_options_ = opt_.association;
  reset({});
}

void EkfSlam::reset(const Pose2& p) {
  x_ = Eigen::Vector3d(p.x, p.y, p.theta);
  P_ = Eigen::Matrix3d::Zero();
  meta_.clear();
  next_id_ = 0;
}

void EkfSlam::setPose(const Pose2& p, const Eigen::Matrix3d& cov) {
  x_.head<3>() = Eigen::Vector3d(p.x, p.y, p.theta);
  P_.topLeftCorner<3, 3>() = cov;
  P_.topRightCorner(3, P_.cols() - 3).setZero();
  P_.bottomLeftCorner(P_.rows() - 3, 3).setZero();
}

void EkfSlam::predict(const Pose2& d, const Eigen::Matrix3d& Q) {
  const double th = x_(2), c = std::cos(th), s = std::sin(th);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -s * d.x - c * d.y;
  F(1, 2) = c * d.x - s * d.y;
  Eigen::Matrix3d G;
  G << c, -s, 0, s, c, 0, 0, 0, 1;
  x_(0) += c * d.x - s * d.y;
  x_(1) += s * d.x + c * d.y;
  x_(2) = wrapAngle(th + d.theta);
  const Eigen::Index n = x_.size();
  P_.topLeftCorner<3, 3>() = F * P_.topLeftCorner<3, 3>() * F.transpose() + G * Q * G.transpose();
  if (n > 3) {
    P_.topRightCorner(3, n - 3) = F * P_.topRightCorner(3, n - 3);
    P_.bottomLeftCorner(n - 3, 3) = P_.topRightCorner(3, n - 3).transpose();
  }
}

int EkfSlam::indexOf(int id) const {
  for (std::size_t k = 0; k < meta_.size(); ++k)
    if (meta_[k].id == id) return static_cast<int>(k);
  return -1;
}

void EkfSlam::addLandmark(int id, const Vec2& z, const Eigen::Matrix2d& Rz) {
  const double th = x_(2), c = std::cos(th), s = std::sin(th);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  const Vec2 l = Vec2(x_(0), x_(1)) + R * z;
  Eigen::Matrix<double, 2, 3> Gx;
  Gx << 1, 0, -s * z.x() - c * z.y(), 0, 1, c * z.x() - s * z.y();
  const Eigen::Index n = x_.size();
  x_.conservativeResize(n + 2);
  x_.segment<2>(n) = l;
  Eigen::MatrixXd P2 = Eigen::MatrixXd::Zero(n + 2, n + 2);
  P2.topLeftCorner(n, n) = P_;
  const Eigen::MatrixXd Pxr = P_.topRows(3);  // 3 x n
  P2.block(n, 0, 2, n) = Gx * Pxr;
  P2.block(0, n, n, 2) = P2.block(n, 0, 2, n).transpose();
  P2.block<2, 2>(n, n) = Gx * P_.topLeftCorner<3, 3>() * Gx.transpose() + R * Rz * R.transpose();
  P_.swap(P2);
  meta_.push_back({id, 1, 0, false});
  next_id_ = std::max(next_id_, id + 1);
}

void EkfSlam::removeLandmark(int k) {
  const Eigen::Index n = x_.size(), i = 3 + 2 * k;
  Eigen::VectorXd x2(n - 2);
  x2 << x_.head(i), x_.tail(n - i - 2);
  Eigen::MatrixXd P2(n - 2, n - 2);
  P2.topLeftCorner(i, i) = P_.topLeftCorner(i, i);
  P2.topRightCorner(i, n - i - 2) = P_.topRightCorner(i, n - i - 2);
  P2.bottomLeftCorner(n - i - 2, i) = P_.bottomLeftCorner(n - i - 2, i);
  P2.bottomRightCorner(n - i - 2, n - i - 2) = P_.bottomRightCorner(n - i - 2, n - i - 2);
  x_.swap(x2);
  P_.swap(P2);
  meta_.erase(meta_.begin() + k);
}

SlamUpdateInfo EkfSlam::update(const std::vector<LandmarkObservation>& obs) {
  SlamUpdateInfo info;
  info.observed = static_cast<int>(obs.size());
  info.assigned.assign(obs.size(), -1);
  const bool mapping = mode_ == SlamMode::kMapping;
  std::vector<int> k_of_obs(obs.size(), -1);
  if (opt_.use_ids) {
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (obs[i].id >= 0) k_of_obs[i] = indexOf(obs[i].id);
  } else {
    std::vector<MapLandmark> cand;
    for (std::size_t k = 0; k < meta_.size(); ++k) {
      const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k);
      // The pose-landmark correlation is ignored in the gate (conservative: it only widens it).
      cand.push_back({meta_[k].id, x_.segment<2>(j), P_.block<2, 2>(j, j), meta_[k].seen});
    }
    const AssociationResult a = associate(obs, cand, pose(), poseCovariance(), opt_.association);
    for (auto [i, k] : a.pairs) k_of_obs[static_cast<std::size_t>(i)] = k;
  }
  std::vector<int> matched;
  for (std::size_t i = 0; i < obs.size(); ++i)
    if (k_of_obs[i] >= 0) matched.push_back(static_cast<int>(i));
  info.matched = static_cast<int>(matched.size());
  double ss = 0.0, ref = 0.0;
  if (!matched.empty()) {
    const Eigen::Index n = x_.size(), m = 2 * static_cast<Eigen::Index>(matched.size());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(m, n);
    Eigen::VectorXd innov(m);
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(m, m);
    const double th = x_(2), c = std::cos(th), s = std::sin(th);
    Eigen::Matrix2d Rt;
    Rt << c, s, -s, c;  // R(theta)^T
    for (std::size_t q = 0; q < matched.size(); ++q) {
      const std::size_t i = static_cast<std::size_t>(matched[q]);
      const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k_of_obs[i]);
      const Vec2 d = x_.segment<2>(j) - x_.head<2>();
      const Vec2 h = Rt * d;
      const Eigen::Index r = 2 * static_cast<Eigen::Index>(q);
      innov.segment<2>(r) = obs[i].p - h;
      H.block<2, 2>(r, 0) = -Rt;
      H.block<2, 1>(r, 2) = Vec2(-s * d.x() + c * d.y(), -c * d.x() - s * d.y());
      if (mapping) H.block<2, 2>(r, j) = Rt;
      R.block<2, 2>(r, r) = obs[i].cov;
    }
    if (mapping) {
      const Eigen::MatrixXd PHt = P_ * H.transpose();
      const Eigen::MatrixXd S = H * PHt + R;
      const Eigen::MatrixXd K = PHt * S.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
      x_ += K * innov;
      P_ -= K * PHt.transpose();
      P_ = 0.5 * (P_ + P_.transpose());
    } else {
      // Map frozen: pose-only update, landmarks treated as known with their marginal covariance.
      const Eigen::Matrix3d Pp = P_.topLeftCorner<3, 3>();
      const Eigen::MatrixXd Hp = H.leftCols(3);
      Eigen::MatrixXd S = Hp * Pp * Hp.transpose() + R;
      for (std::size_t q = 0; q < matched.size(); ++q) {
        const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k_of_obs[static_cast<std::size_t>(matched[q])]);
        const Eigen::Index r = 2 * static_cast<Eigen::Index>(q);
        S.block<2, 2>(r, r) += Rt * P_.block<2, 2>(j, j) * Rt.transpose();
      }
      const Eigen::MatrixXd K = Pp * Hp.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(m, m));
      x_.head<3>() += K * innov;
      P_.topLeftCorner<3, 3>() = (Eigen::Matrix3d::Identity() - K * Hp) * Pp;
    }
    x_(2) = wrapAngle(x_(2));
    // Residuals after the update, for the quality score.
    const double c2 = std::cos(x_(2)), s2 = std::sin(x_(2));
    Eigen::Matrix2d Rt2;
    Rt2 << c2, s2, -s2, c2;
    for (int i : matched) {
      const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k_of_obs[static_cast<std::size_t>(i)]);
      ss += (obs[static_cast<std::size_t>(i)].p - Rt2 * (x_.segment<2>(j) - x_.head<2>())).squaredNorm();
      ref += obs[static_cast<std::size_t>(i)].cov.trace() + P_.block<2, 2>(j, j).trace();
    }
  }
  std::vector<char> seen_now(meta_.size(), 0);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (k_of_obs[i] < 0) continue;
    Meta& mt = meta_[static_cast<std::size_t>(k_of_obs[i])];
    seen_now[static_cast<std::size_t>(k_of_obs[i])] = 1;
    if (mapping) ++mt.seen;
    info.assigned[i] = mt.id;
  }
  // New landmarks.
  if (mapping) {
    const Pose2 p = pose();
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (k_of_obs[i] >= 0 || (opt_.use_ids && obs[i].id < 0)) continue;
      const Vec2 w = p * obs[i].p;
      bool clear = true;
      if (!opt_.use_ids)
        for (std::size_t k = 0; k < meta_.size() && clear; ++k)
          if ((x_.segment<2>(3 + 2 * static_cast<Eigen::Index>(k)) - w).norm() < opt_.new_landmark_clearance_m)
            clear = false;
      if (!clear) continue;
      const int id = opt_.use_ids ? obs[i].id : next_id_;
      addLandmark(id, obs[i].p, obs[i].cov);
      seen_now.push_back(1);
      info.assigned[i] = id;
      ++info.added;
    }
    // Confirmation and pruning.
    const Pose2 inv = pose().inverse();
    for (int k = static_cast<int>(meta_.size()) - 1; k >= 0; --k) {
      Meta& mt = meta_[static_cast<std::size_t>(k)];
      if (seen_now[static_cast<std::size_t>(k)]) {
        mt.missed = 0;
        if (mt.seen >= opt_.confirm_after) mt.confirmed = true;
        continue;
      }
      if (mt.confirmed) continue;
      const Vec2 v = inv * Vec2(x_.segment<2>(3 + 2 * k));
      if (v.norm() < opt_.sensor_range_m && std::abs(std::atan2(v.y(), v.x())) < 0.5 * opt_.sensor_fov_rad &&
          ++mt.missed >= opt_.prune_misses) {
        removeLandmark(k);
        ++info.pruned;
      }
    }
  }
  if (!matched.empty())
    info.quality = localisationQuality(info.observed, info.matched, std::sqrt(ss / static_cast<double>(matched.size())),
                                       std::sqrt(ref / static_cast<double>(matched.size())));
  last_quality_ = info.quality;
  return info;
}

LandmarkMap EkfSlam::map() const {
  LandmarkMap m;
  for (std::size_t k = 0; k < meta_.size(); ++k) {
    if (!meta_[k].confirmed) continue;
    const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k);
    m.landmarks.push_back({meta_[k].id, x_.segment<2>(j), P_.block<2, 2>(j, j), meta_[k].seen});
  }
  return m;
}

void EkfSlam::loadMap(const LandmarkMap& map) {
  const Pose2 p = pose();
  const Eigen::Matrix3d c = poseCovariance();
  reset(p);
  const Eigen::Index n = 3 + 2 * static_cast<Eigen::Index>(map.landmarks.size());
  x_.conservativeResize(n);
  Eigen::MatrixXd P2 = Eigen::MatrixXd::Zero(n, n);
  P2.topLeftCorner<3, 3>() = c;
  for (std::size_t k = 0; k < map.landmarks.size(); ++k) {
    const Eigen::Index j = 3 + 2 * static_cast<Eigen::Index>(k);
    x_.segment<2>(j) = map.landmarks[k].p;
    P2.block<2, 2>(j, j) = map.landmarks[k].cov;
    meta_.push_back({map.landmarks[k].id, std::max(1, map.landmarks[k].observations), 0, true});
    next_id_ = std::max(next_id_, map.landmarks[k].id + 1);
  }
  P_.swap(P2);
}

// ---- shared parts of the interface ----

Result<Relocalisation> LandmarkSlam::relocalise(const std::vector<LandmarkObservation>& obs) {
  const LandmarkMap m = map();
  if (m.landmarks.size() < 3) return makeError(ErrorCode::kUnavailable, "relocalisation needs a map of at least 3 landmarks");
  const auto r = bisnav::relocalise(obs, m.landmarks, reloc_options_);
  if (!r) {
    return makeError(ErrorCode::kNotFound, "relocalisation failed: fewer than " +
                                               std::to_string(reloc_options_.min_clique) +
                                               " observed landmarks match the map consistently",
                     std::to_string(obs.size()) + " observations, " + std::to_string(m.landmarks.size()) + " map landmarks");
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  const double s2 = std::max(r->rms_m * r->rms_m, 1e-4);
  cov(0, 0) = cov(1, 1) = s2;
  cov(2, 2) = s2 / 4.0;
  setPose(r->map_from_vehicle, cov);
  last_quality_ = r->quality;
  return *r;
}

std::unique_ptr<LandmarkSlam> makeLandmarkSlam(SlamFilterType type, const SlamOptions& options) {
  if (type == SlamFilterType::kEkf) return std::make_unique<EkfSlam>(options);
  return std::make_unique<GeometricProjectionFilter>(options);
}

Result<SlamFilterType> parseSlamFilterType(const std::string& name) {
  if (name == "gpf") return SlamFilterType::kGpf;
  if (name == "ekf") return SlamFilterType::kEkf;
  return makeError(ErrorCode::kInvalidArgument, "unknown SLAM filter '" + name + "'", "allowed: gpf, ekf");
}

}  // namespace bisnav
