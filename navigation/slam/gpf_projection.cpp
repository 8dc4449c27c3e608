// Geometric Projection Filter: scalar filters on pose-invariant quantities and the projection onto
// the consistent manifold (tech-notes §5 steps 3-4; design/verify/gpf.py).
#include <algorithm>
#include <cmath>
#include <unordered_set>

#include <Eigen/Dense>

#include "navigation/slam/gpf.hpp"
#include "navigation/slam/gpf_residual.hpp"
#include "navigation/slam/rigid_fit.hpp"

namespace bisnav {
namespace {

std::uint64_t pairKey(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}
std::uint64_t tripletKey(int a, int b, int c) {
  return (static_cast<std::uint64_t>(a) << 42) | (static_cast<std::uint64_t>(b) << 21) | static_cast<std::uint64_t>(c);
}
using gpf_detail::orientedAngle;

}  // namespace

void GeometricProjectionFilter::kalman(std::uint32_t ci, double z, double r, bool angle) {
  Constraint& c = cons_[ci];
  const double K = c.v / (c.v + r);
  const double innov = angle ? angleDiff(z, c.m) : z - c.m;
  c.m = angle ? wrapAngle(c.m + K * innov) : c.m + K * innov;
  c.v = (1.0 - K) * c.v;
}

std::uint32_t GeometricProjectionFilter::newConstraint(int a, int b, int c, double m, double v) {
  std::uint32_t ci;
  const Constraint con{a, b, c, m, v, true};
  if (!free_cons_.empty()) {
    ci = free_cons_.back();
    free_cons_.pop_back();
    cons_[ci] = con;
  } else {
    ci = static_cast<std::uint32_t>(cons_.size());
    cons_.push_back(con);
  }
  lms_[static_cast<std::size_t>(a)].constraints.push_back(ci);
  lms_[static_cast<std::size_t>(b)].constraints.push_back(ci);
  if (c >= 0) lms_[static_cast<std::size_t>(c)].constraints.push_back(ci);
  return ci;
}

void GeometricProjectionFilter::rebuildConstraints() {
  // Constraints of a loaded map: the same neighbourhoods as filterConstraints() (nearest
  // neighbours within the sensor range), means from the map geometry, variances from the map
  // covariances, so that mapping can continue on it and its geometry stays stiff.
  const std::size_t n = lms_.size();
  std::vector<std::pair<double, std::size_t>> nb;
  for (std::size_t i = 0; i < n; ++i) {
    if (!lms_[i].alive) continue;
    nb.clear();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i || !lms_[j].alive) continue;
      const double d = (lms_[i].p - lms_[j].p).norm();
      if (d < opt_.sensor_range_m) nb.emplace_back(d, j);
    }
    std::sort(nb.begin(), nb.end());
    const double vi = landmarkVar(lms_[i]);
    const std::size_t kp = std::min<std::size_t>(nb.size(), static_cast<std::size_t>(opt_.neighbours_pairs));
    for (std::size_t q = 0; q < kp; ++q) {
      const int a = static_cast<int>(i), b = static_cast<int>(nb[q].second);
      const std::uint64_t key = pairKey(a, b);
      if (pairs_.count(key)) continue;
      pairs_[key] = newConstraint(std::min(a, b), std::max(a, b), -1, nb[q].first,
                                  vi + landmarkVar(lms_[nb[q].second]));
    }
    std::vector<std::size_t> arms;
    for (const auto& [d, j] : nb) {
      if (d < opt_.min_triplet_arm_m) continue;
      arms.push_back(j);
      if (static_cast<int>(arms.size()) >= opt_.neighbours_triplets) break;
    }
    for (std::size_t p = 0; p < arms.size(); ++p)
      for (std::size_t q = p + 1; q < arms.size(); ++q) {
        std::size_t j = arms[p], k = arms[q];
        if (j > k) std::swap(j, k);
        const int a = static_cast<int>(i), b = static_cast<int>(j), c = static_cast<int>(k);
        const std::uint64_t key = tripletKey(a, b, c);
        if (triplets_.count(key)) continue;
        const Vec2 &pa = lms_[i].p, &pb = lms_[j].p, &pc = lms_[k].p;
        const double r = (vi + landmarkVar(lms_[j])) / (pa - pb).squaredNorm() +
                         (vi + landmarkVar(lms_[k])) / (pa - pc).squaredNorm();
        triplets_[key] = newConstraint(a, b, c, orientedAngle(pa, pb, pc), r);
      }
  }
}

void GeometricProjectionFilter::filterConstraints(const std::vector<int>& slots,
                                                  const std::vector<LandmarkObservation>& obs,
                                                  const std::vector<int>& slot_of_obs) {
  struct Seen {
    int slot;
    Vec2 z;
    double var;
    Eigen::Matrix2d cov;
  };
  std::vector<Seen> seen;
  std::unordered_set<int> dup;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const int s = slot_of_obs[i];
    if (s < 0 || !dup.insert(s).second) continue;
    seen.push_back({s, obs[i].p, 0.5 * obs[i].cov.trace(), obs[i].cov});
  }
  (void)slots;
  const std::size_t n = seen.size();
  if (n < 2) return;
  std::unordered_set<std::uint64_t> done_pairs;
  std::vector<std::pair<double, std::size_t>> nb;
  for (std::size_t i = 0; i < n; ++i) {
    nb.clear();
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) nb.emplace_back((seen[i].z - seen[j].z).norm(), j);
    std::sort(nb.begin(), nb.end());
    // Distances to the nearest co-observed neighbours.
    const std::size_t kp = std::min<std::size_t>(nb.size(), static_cast<std::size_t>(opt_.neighbours_pairs));
    for (std::size_t q = 0; q < kp; ++q) {
      const std::size_t j = nb[q].second;
      const int a = seen[i].slot, b = seen[j].slot;
      const std::uint64_t key = pairKey(a, b);
      if (!done_pairs.insert(key).second) continue;
      const double d = nb[q].first;
      double r = seen[i].var + seen[j].var;
      if (opt_.directional_variance) {
        Vec2 gr[3];
        (void)gpf_detail::constraintResidual(seen[i].z, seen[j].z, nullptr, 0.0, gr);
        r = gr[0].dot(seen[i].cov * gr[0]) + gr[1].dot(seen[j].cov * gr[1]) + 1e-12;
      }
      const auto it = pairs_.find(key);
      if (it == pairs_.end()) {
        pairs_[key] = newConstraint(std::min(a, b), std::max(a, b), -1, d, r);
      } else {
        kalman(it->second, d, r, false);
      }
    }
    // Oriented angles at i between pairs of its nearest neighbours (arms long enough).
    std::vector<std::size_t> arms;
    for (const auto& [d, j] : nb) {
      if (d < opt_.min_triplet_arm_m) continue;
      arms.push_back(j);
      if (static_cast<int>(arms.size()) >= opt_.neighbours_triplets) break;
    }
    for (std::size_t p = 0; p < arms.size(); ++p) {
      for (std::size_t q = p + 1; q < arms.size(); ++q) {
        std::size_t j = arms[p], k = arms[q];
        if (seen[j].slot > seen[k].slot) std::swap(j, k);
        const int a = seen[i].slot, b = seen[j].slot, c = seen[k].slot;
        const double ang = orientedAngle(seen[i].z, seen[j].z, seen[k].z);
        const double dij2 = (seen[i].z - seen[j].z).squaredNorm(), dik2 = (seen[i].z - seen[k].z).squaredNorm();
        double r = (seen[i].var + seen[j].var) / dij2 + (seen[i].var + seen[k].var) / dik2;
        if (opt_.directional_variance) {
          Vec2 gr[3];
          (void)gpf_detail::constraintResidual(seen[i].z, seen[j].z, &seen[k].z, 0.0, gr);
          r = gr[0].dot(seen[i].cov * gr[0]) + gr[1].dot(seen[j].cov * gr[1]) + gr[2].dot(seen[k].cov * gr[2]) + 1e-12;
        }
        const std::uint64_t key = tripletKey(a, b, c);
        const auto it = triplets_.find(key);
        if (it == triplets_.end()) {
          triplets_[key] = newConstraint(a, b, c, ang, r);
        } else {
          kalman(it->second, ang, r, true);
        }
      }
    }
  }
}

void GeometricProjectionFilter::project(const std::vector<int>& slots_in) {
  std::vector<int> slots;
  std::vector<int> var_of(lms_.size(), -1);
  for (int s : slots_in) {
    if (var_of[static_cast<std::size_t>(s)] >= 0) continue;
    var_of[static_cast<std::size_t>(s)] = static_cast<int>(slots.size());
    slots.push_back(s);
  }
  const int nv = static_cast<int>(slots.size());
  if (nv < 2) return;
  std::vector<std::uint32_t> cs;
  std::vector<char> mark(cons_.size(), 0);
  bool any_fixed = false;
  for (int s : slots)
    for (std::uint32_t ci : lms_[static_cast<std::size_t>(s)].constraints) {
      if (!cons_[ci].alive || mark[ci]) continue;
      mark[ci] = 1;
      cs.push_back(ci);
      const Constraint& c = cons_[ci];
      if (var_of[static_cast<std::size_t>(c.a)] < 0 || var_of[static_cast<std::size_t>(c.b)] < 0 ||
          (c.c >= 0 && var_of[static_cast<std::size_t>(c.c)] < 0))
        any_fixed = true;
    }
  if (cs.empty()) return;
  // Sighting priors of the variables (see SlamOptions::sighting_prior): mean and the information
  // of one average sighting. They also fix the gauge.
  std::vector<Eigen::Matrix2d> prior_info;
  std::vector<Vec2> prior_mean;
  if (opt_.sighting_prior) {
    prior_info.resize(static_cast<std::size_t>(nv), Eigen::Matrix2d::Zero());
    prior_mean.resize(static_cast<std::size_t>(nv), Vec2::Zero());
    for (int k = 0; k < nv; ++k) {
      const Landmark& l = lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])];
      if (l.s_n <= 0) continue;
      prior_mean[static_cast<std::size_t>(k)] = l.s_info.ldlt().solve(l.s_vec);
      prior_info[static_cast<std::size_t>(k)] = l.s_info * (opt_.sighting_prior_weight / static_cast<double>(l.s_n));
      any_fixed = true;
    }
  }
  std::vector<Vec2> before(static_cast<std::size_t>(nv));
  for (int k = 0; k < nv; ++k) before[static_cast<std::size_t>(k)] = lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])].p;

  const int n = 2 * nv;
  Eigen::MatrixXd H(n, n);
  Eigen::VectorXd g(n);
  auto cost = [&]() {
    double c2 = 0.0;
    for (std::uint32_t ci : cs) {
      const Constraint& c = cons_[ci];
      const double r = residual(c, nullptr);
      c2 += r * r / c.v;
    }
    for (std::size_t k = 0; k < prior_info.size(); ++k) {
      const Vec2 d = lms_[static_cast<std::size_t>(slots[k])].p - prior_mean[k];
      c2 += d.dot(prior_info[k] * d);
    }
    return c2;
  };
  double c_old = cost();
  for (int it = 0; it < opt_.projection_iterations; ++it) {
    H.setZero();
    g.setZero();
    for (std::uint32_t ci : cs) {
      const Constraint& c = cons_[ci];
      const int idx[3] = {c.a, c.b, c.c};
      Vec2 grad[3] = {Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
      const double r = residual(c, grad);
      const double w = 1.0 / c.v;
      const int m = c.c < 0 ? 2 : 3;
      for (int p = 0; p < m; ++p) {
        const int vp = var_of[static_cast<std::size_t>(idx[p])];
        if (vp < 0) continue;
        g.segment<2>(2 * vp) += w * r * grad[p];
        for (int q = 0; q < m; ++q) {
          const int vq = var_of[static_cast<std::size_t>(idx[q])];
          if (vq < 0) continue;
          H.block<2, 2>(2 * vp, 2 * vq) += w * grad[p] * grad[q].transpose();
        }
      }
    }
    for (std::size_t k = 0; k < prior_info.size(); ++k) {
      const Vec2 d = lms_[static_cast<std::size_t>(slots[k])].p - prior_mean[k];
      g.segment<2>(2 * static_cast<int>(k)) += prior_info[k] * d;
      H.block<2, 2>(2 * static_cast<int>(k), 2 * static_cast<int>(k)) += prior_info[k];
    }
    const double mu = 1e-3 * H.diagonal().mean() + 1e-12;
    H.diagonal().array() += mu;
    const Eigen::VectorXd dx = -H.ldlt().solve(g);
    if (!dx.allFinite()) break;
    for (int k = 0; k < nv; ++k) lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])].p += dx.segment<2>(2 * k);
    const double c_new = cost();
    if (c_new > c_old) {
      for (int k = 0; k < nv; ++k) lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])].p -= dx.segment<2>(2 * k);
      break;
    }
    c_old = c_new;
    if (dx.lpNorm<Eigen::Infinity>() < 1e-6) break;
  }
  // Gauge: with no fixed landmark in the problem, re-anchor rigidly on the previous positions.
  if (!any_fixed) {
    std::vector<Vec2> now(static_cast<std::size_t>(nv));
    std::vector<double> w(static_cast<std::size_t>(nv));
    for (int k = 0; k < nv; ++k) {
      const Landmark& l = lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])];
      now[static_cast<std::size_t>(k)] = l.p;
      w[static_cast<std::size_t>(k)] = static_cast<double>(l.seen);
    }
    const Pose2 T = procrustes(now, before, w);
    for (int k = 0; k < nv; ++k) lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])].p = T * now[static_cast<std::size_t>(k)];
  }
  // Literal step 4 of the reconstruction (optional, off by default): the projected, mutually
  // consistent values replace the filtered means. With it the means follow the map, the variances
  // keep shrinking, and after a few sightings no measurement can move the map any more.
  if (!opt_.overwrite_projected_means) return;
  for (std::uint32_t ci : cs) {
    Constraint& c = cons_[ci];
    const Vec2& pa = lms_[static_cast<std::size_t>(c.a)].p;
    const Vec2& pb = lms_[static_cast<std::size_t>(c.b)].p;
    c.m = c.c < 0 ? (pa - pb).norm() : orientedAngle(pa, pb, lms_[static_cast<std::size_t>(c.c)].p);
  }
}

double GeometricProjectionFilter::residual(const Constraint& c, Vec2* grad) const {
  const Vec2& pa = lms_[static_cast<std::size_t>(c.a)].p;
  const Vec2& pb = lms_[static_cast<std::size_t>(c.b)].p;
  return gpf_detail::constraintResidual(pa, pb, c.c < 0 ? nullptr : &lms_[static_cast<std::size_t>(c.c)].p, c.m,
                                        grad);
}

double GeometricProjectionFilter::maxResidual() const {
  double mx = 0.0;
  for (const auto& c : cons_) {
    if (!c.alive) continue;
    mx = std::max(mx, std::abs(residual(c, nullptr)) / std::sqrt(c.v));
  }
  return mx;
}

}  // namespace bisnav
