// Geometric Projection Filter: association, pose, landmark life cycle (see gpf.hpp; tech-notes §5).
// The constraint filters and the projection are in gpf_projection.cpp.
#include "navigation/slam/gpf.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "navigation/slam/odometry_prediction.hpp"
#include "navigation/slam/rigid_fit.hpp"

namespace bisnav {

GeometricProjectionFilter::GeometricProjectionFilter(SlamOptions options) : opt_(std::move(options)) {
  reloc_options_ = opt_.association;
}

void GeometricProjectionFilter::reset(const Pose2& p) {
  pose_ = p;
  cov_.setZero();
  lms_.clear();
  slot_of_id_.clear();
  cons_.clear();
  pairs_.clear();
  triplets_.clear();
  free_cons_.clear();
  next_id_ = 0;
  global_lambda_ = 1e-4;
}

void GeometricProjectionFilter::predict(const Pose2& delta, const Eigen::Matrix3d& cov) {
  composeWithCovariance(pose_, cov_, delta, cov);
}

int GeometricProjectionFilter::slotOf(int id) const {
  const auto it = slot_of_id_.find(id);
  return it == slot_of_id_.end() ? -1 : it->second;
}

int GeometricProjectionFilter::addLandmark(int id, const Vec2& p, double var) {
  Landmark l;
  l.id = id;
  l.p = p;
  l.obs_var_sum = var;
  l.seen = 1;
  lms_.push_back(std::move(l));
  const int slot = static_cast<int>(lms_.size()) - 1;
  slot_of_id_[id] = slot;
  next_id_ = std::max(next_id_, id + 1);
  return slot;
}

void GeometricProjectionFilter::removeLandmark(int slot) {
  Landmark& l = lms_[static_cast<std::size_t>(slot)];
  for (std::uint32_t ci : l.constraints) {
    Constraint& c = cons_[ci];
    if (!c.alive) continue;
    c.alive = false;
    auto key2 = [](int a, int b) { return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b); };
    if (c.c < 0) {
      pairs_.erase(key2(std::min(c.a, c.b), std::max(c.a, c.b)));
    } else {
      triplets_.erase((static_cast<std::uint64_t>(c.a) << 42) | (static_cast<std::uint64_t>(c.b) << 21) |
                      static_cast<std::uint64_t>(c.c));
    }
    free_cons_.push_back(ci);
  }
  l.constraints.clear();
  l.alive = false;
  slot_of_id_.erase(l.id);
}

double GeometricProjectionFilter::landmarkVar(const Landmark& l) const {
  const double f = opt_.landmark_sigma_floor * opt_.landmark_sigma_floor;
  return l.obs_var_sum / std::max(1, l.seen) / std::max(1, l.seen) * 1.0 + f;
}

void GeometricProjectionFilter::fuseSighting(Landmark& l, const LandmarkObservation& z) {
  const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  Eigen::Matrix<double, 2, 3> J;
  J << 1, 0, -s * z.p.x() - c * z.p.y(), 0, 1, c * z.p.x() - s * z.p.y();
  Eigen::Matrix2d C = R * z.cov * R.transpose() + J * cov_ * J.transpose();
  C.diagonal().array() += 1e-10;
  const Eigen::Matrix2d W = C.inverse();
  l.s_info += W;
  l.s_vec += W * (pose_ * z.p);
  ++l.s_n;
}

std::vector<MapLandmark> GeometricProjectionFilter::candidates(std::vector<int>& slot_of_candidate) const {
  std::vector<MapLandmark> out;
  slot_of_candidate.clear();
  for (std::size_t s = 0; s < lms_.size(); ++s) {
    const Landmark& l = lms_[s];
    if (!l.alive) continue;
    MapLandmark m;
    m.id = l.id;
    m.p = l.p;
    m.cov = Eigen::Matrix2d::Identity() * landmarkVar(l);
    m.observations = l.seen;
    out.push_back(m);
    slot_of_candidate.push_back(static_cast<int>(s));
  }
  return out;
}

SlamUpdateInfo GeometricProjectionFilter::update(const std::vector<LandmarkObservation>& obs) {
  SlamUpdateInfo info;
  info.observed = static_cast<int>(obs.size());
  info.assigned.assign(obs.size(), -1);
  const bool mapping = mode_ == SlamMode::kMapping;
  std::vector<int> slot_of_obs(obs.size(), -1);
  // 1. Data association.
  if (opt_.use_ids) {
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (obs[i].id >= 0) slot_of_obs[i] = slotOf(obs[i].id);
  } else {
    std::vector<int> slot_of_cand;
    const std::vector<MapLandmark> cand = candidates(slot_of_cand);
    const AssociationResult a = associate(obs, cand, pose_, cov_, opt_.association);
    for (auto [i, c] : a.pairs) slot_of_obs[static_cast<std::size_t>(i)] = slot_of_cand[static_cast<std::size_t>(c)];
  }
  // 2. Pose from the matched landmarks with the odometry prediction as prior.
  const Pose2 predicted = pose_;
  const Eigen::Matrix3d predicted_cov = cov_ + Eigen::Matrix3d::Identity() * 1e-12;
  auto fit = [&](Eigen::Matrix3d* cov_out, double* rms_out, double* ref_out) {
    std::vector<PointMatch> pm;
    std::vector<Vec2> zs, xs;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const int s = slot_of_obs[i];
      if (s < 0) continue;
      const Landmark& l = lms_[static_cast<std::size_t>(s)];
      pm.push_back({obs[i].p, obs[i].cov, l.p, Eigen::Matrix2d::Identity() * landmarkVar(l)});
      zs.push_back(obs[i].p);
      xs.push_back(l.p);
    }
    if (pm.empty()) return predicted;
    Pose2 init = predicted;
    if (pm.size() >= 2) {
      const Pose2 pr = procrustes(zs, xs);
      if ((pr.translation() - predicted.translation()).norm() < 3.0) init = pr;
    }
    const bool use_prior = predicted_cov.trace() > 1e-10;
    const Pose2 T = fitPose(pm, init, use_prior ? &predicted : nullptr, use_prior ? &predicted_cov : nullptr,
                            cov_out, 6);
    if (rms_out) {
      double ss = 0.0, ref = 0.0;
      for (const auto& m : pm) {
        ss += (T * m.z - m.x).squaredNorm();
        ref += m.cov_z.trace() + m.cov_x.trace();
      }
      *rms_out = std::sqrt(ss / static_cast<double>(pm.size()));
      *ref_out = std::sqrt(ref / static_cast<double>(pm.size()));
    }
    return T;
  };
  Eigen::Matrix3d fit_cov = predicted_cov;
  pose_ = fit(&fit_cov, nullptr, nullptr);
  std::vector<char> matched_before(obs.size(), 0);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    matched_before[i] = slot_of_obs[i] >= 0 ? 1 : 0;
    info.matched += matched_before[i];
  }
  if (info.matched > 0) cov_ = fit_cov;

  if (mapping) {
    // 3. New landmarks (tentative) for unmatched observations clear of existing ones.
    for (std::size_t i = 0; i < obs.size(); ++i) {
      if (slot_of_obs[i] >= 0) continue;
      if (opt_.use_ids && obs[i].id < 0) continue;
      const Vec2 w = pose_ * obs[i].p;
      bool clear = true;
      if (!opt_.use_ids) {
        for (const auto& l : lms_)
          if (l.alive && (l.p - w).norm() < opt_.new_landmark_clearance_m) {
            clear = false;
            break;
          }
      }
      if (!clear) continue;
      const int id = opt_.use_ids ? obs[i].id : next_id_;
      slot_of_obs[i] = addLandmark(id, w, 0.5 * obs[i].cov.trace());
      fuseSighting(lms_[static_cast<std::size_t>(slot_of_obs[i])], obs[i]);
      ++info.added;
    }
    // 4. Scalar filters on the pose-invariant quantities, then projection.
    std::vector<int> slots;
    for (std::size_t i = 0; i < obs.size(); ++i)
      if (slot_of_obs[i] >= 0) slots.push_back(slot_of_obs[i]);
    filterConstraints(slots, obs, slot_of_obs);
    project(slots);
    relaxGlobal(opt_.global_iterations);
    // 5. Pose again, on the projected map.
    if (info.matched > 0) {
      Eigen::Matrix3d c2 = fit_cov;
      pose_ = fit(&c2, nullptr, nullptr);
      cov_ = c2;
    }
  }
  // Sighting counters, confirmation and pruning of spurious tentative landmarks.
  std::vector<char> seen_now(lms_.size(), 0);
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const int s = slot_of_obs[i];
    if (s < 0) continue;
    seen_now[static_cast<std::size_t>(s)] = 1;
    Landmark& l = lms_[static_cast<std::size_t>(s)];
    if (matched_before[i] && mapping) {
      ++l.seen;
      l.obs_var_sum += 0.5 * obs[i].cov.trace();
      fuseSighting(l, obs[i]);
    }
    info.assigned[i] = l.id;
  }
  info.pruned = 0;
  const double half_fov = 0.5 * opt_.sensor_fov_rad;
  for (std::size_t s = 0; s < lms_.size(); ++s) {
    Landmark& l = lms_[s];
    if (!l.alive) continue;
    if (seen_now[s]) {
      l.missed = 0;
      if (l.seen >= opt_.confirm_after) l.confirmed = true;
      continue;
    }
    if (l.confirmed || !mapping) continue;
    const Vec2 v = pose_.inverse() * l.p;
    if (v.norm() < opt_.sensor_range_m && std::abs(std::atan2(v.y(), v.x())) < half_fov) {
      if (++l.missed >= opt_.prune_misses) {
        removeLandmark(static_cast<int>(s));
        ++info.pruned;
      }
    }
  }
  double rms = 0.0, ref = 0.0;
  if (info.matched > 0) {
    (void)fit(nullptr, &rms, &ref);
    info.quality = localisationQuality(info.observed, info.matched, rms, ref);
  }
  last_quality_ = info.quality;
  return info;
}

LandmarkMap GeometricProjectionFilter::map() const {
  LandmarkMap m;
  for (const auto& l : lms_) {
    if (!l.alive || !l.confirmed) continue;
    m.landmarks.push_back({l.id, l.p, Eigen::Matrix2d::Identity() * landmarkVar(l), l.seen});
  }
  return m;
}

void GeometricProjectionFilter::loadMap(const LandmarkMap& map) {
  const Pose2 p = pose_;
  const Eigen::Matrix3d c = cov_;
  reset(p);
  cov_ = c;
  for (const auto& ml : map.landmarks) {
    const int s = addLandmark(ml.id, ml.p, 0.5 * ml.cov.trace());
    Landmark& l = lms_[static_cast<std::size_t>(s)];
    l.seen = std::max(1, ml.observations);
    l.obs_var_sum = 0.5 * ml.cov.trace() * l.seen * l.seen;
    l.confirmed = true;
  }
  rebuildConstraints();
}

}  // namespace bisnav
