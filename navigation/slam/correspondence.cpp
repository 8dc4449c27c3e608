// Correspondence-graph data association (see correspondence.hpp; tech-notes §5 step 2).
#include "navigation/slam/correspondence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Dense>

#include "navigation/slam/rigid_fit.hpp"

namespace bisnav {
namespace {

class Bits {
 public:
  explicit Bits(std::size_t n = 0) : w_((n + 63) / 64, 0) {}
  void set(std::size_t i) { w_[i >> 6] |= (std::uint64_t{1} << (i & 63)); }
  void reset(std::size_t i) { w_[i >> 6] &= ~(std::uint64_t{1} << (i & 63)); }
  bool test(std::size_t i) const { return (w_[i >> 6] >> (i & 63)) & 1U; }
  bool any() const {
    for (auto x : w_)
      if (x) return true;
    return false;
  }
  std::size_t count() const {
    std::size_t c = 0;
    for (auto x : w_) c += static_cast<std::size_t>(__builtin_popcountll(x));
    return c;
  }
  Bits operator&(const Bits& o) const {
    Bits r = *this;
    for (std::size_t k = 0; k < w_.size(); ++k) r.w_[k] &= o.w_[k];
    return r;
  }
  Bits operator|(const Bits& o) const {
    Bits r = *this;
    for (std::size_t k = 0; k < w_.size(); ++k) r.w_[k] |= o.w_[k];
    return r;
  }
  Bits minus(const Bits& o) const {
    Bits r = *this;
    for (std::size_t k = 0; k < w_.size(); ++k) r.w_[k] &= ~o.w_[k];
    return r;
  }
  std::size_t andCount(const Bits& o) const {
    std::size_t c = 0;
    for (std::size_t k = 0; k < w_.size(); ++k) c += static_cast<std::size_t>(__builtin_popcountll(w_[k] & o.w_[k]));
    return c;
  }
  template <typename F>
  void forEach(F f) const {
    for (std::size_t k = 0; k < w_.size(); ++k) {
      std::uint64_t x = w_[k];
      while (x) {
        const int b = __builtin_ctzll(x);
        f(k * 64 + static_cast<std::size_t>(b));
        x &= x - 1;
      }
    }
  }

 private:
  std::vector<std::uint64_t> w_;
};

struct CliqueSearch {
  const std::vector<Bits>& adj;
  std::size_t budget;
  std::size_t calls = 0;
  std::vector<int> best, r;

  void run(Bits P, Bits X) {
    if (++calls > budget) return;
    if (!P.any()) {
      if (!X.any() && r.size() > best.size()) best = r;
      if (r.size() > best.size()) best = r;  // maximal w.r.t. the budgeted search: keep the largest
      return;
    }
    if (r.size() + P.count() <= best.size()) return;
    std::size_t pivot = 0, pivot_deg = 0;
    bool have = false;
    (P | X).forEach([&](std::size_t u) {
      const std::size_t d = P.andCount(adj[u]);
      if (!have || d > pivot_deg) {
        pivot = u;
        pivot_deg = d;
        have = true;
      }
    });
    const Bits cand = P.minus(adj[pivot]);
    std::vector<std::size_t> vs;
    cand.forEach([&](std::size_t v) { vs.push_back(v); });
    for (std::size_t v : vs) {
      if (calls > budget) return;
      r.push_back(static_cast<int>(v));
      run(P & adj[v], X & adj[v]);
      r.pop_back();
      P.reset(v);
      X.set(v);
      if (r.size() + P.count() <= best.size()) return;
    }
  }
};

double variance(const Eigen::Matrix2d& c) { return 0.5 * c.trace(); }

double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - a;
  return u.x() * v.y() - u.y() * v.x();  // twice the signed area
}

// True when the clique is a mirror image (majority of well-conditioned triangles flipped).
// A triangle is well conditioned when it has at least min_area AND its smallest height (twice the
// area over the longest side) clears the position noise of its vertices (k_sigma sigmas +
// tau_floor) in the scan and in the map: the orientation of (nearly) collinear points, e.g. a row
// of reflectors along an aisle, is decided by the noise, and counting it rejected correct cliques
// (carpark_slam_mapping: 189 scans with 3-6 reflectors of the middle aisle in view unmatched).
bool isMirror(const std::vector<std::pair<int, int>>& cl, const std::vector<LandmarkObservation>& z,
              const std::vector<MapLandmark>& map, const AssociationOptions& opt) {
  const std::size_t n = cl.size();
  if (n < 3) return false;
  int agree = 0, disagree = 0;
  auto height = [](const Vec2& a, const Vec2& b, const Vec2& c, double cross) {
    const double longest = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm(), 1e-9});
    return std::abs(cross) / longest;
  };
  auto test = [&](std::size_t i, std::size_t j, std::size_t k) {
    const auto& zi = z[cl[i].first];
    const auto& zj = z[cl[j].first];
    const auto& zk = z[cl[k].first];
    const auto& mi = map[cl[i].second];
    const auto& mj = map[cl[j].second];
    const auto& mk = map[cl[k].second];
    const double oz = orient(zi.p, zj.p, zk.p);
    const double om = orient(mi.p, mj.p, mk.p);
    if (std::abs(oz) < 2 * opt.min_triangle_area || std::abs(om) < 2 * opt.min_triangle_area) return;
    const double var = variance(zi.cov) + variance(zj.cov) + variance(zk.cov) + variance(mi.cov) +
                       variance(mj.cov) + variance(mk.cov);
    const double tol = opt.k_sigma * std::sqrt(var) + opt.tau_floor;
    if (height(zi.p, zj.p, zk.p, oz) < tol || height(mi.p, mj.p, mk.p, om) < tol) return;
    (oz * om > 0 ? agree : disagree)++;
  };
  if (n <= 10) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j)
        for (std::size_t k = j + 1; k < n; ++k) test(i, j, k);
  } else {
    for (std::size_t i = 0; i < n; ++i) test(i, (i + 1) % n, (i + n / 2) % n);
  }
  return disagree > agree;
}

}  // namespace

std::vector<int> maximumClique(const std::vector<std::vector<int>>& adjacency, std::size_t node_budget,
                               bool* budget_exhausted) {
  const std::size_t n = adjacency.size();
  std::vector<Bits> adj(n, Bits(n));
  for (std::size_t i = 0; i < n; ++i)
    for (int j : adjacency[i])
      if (static_cast<std::size_t>(j) != i) adj[i].set(static_cast<std::size_t>(j));
  CliqueSearch s{adj, node_budget, 0, {}, {}};
  Bits P(n);
  for (std::size_t i = 0; i < n; ++i) P.set(i);
  s.run(P, Bits(n));
  if (budget_exhausted) *budget_exhausted = s.calls > node_budget;
  std::sort(s.best.begin(), s.best.end());
  return s.best;
}

AssociationResult associate(const std::vector<LandmarkObservation>& z, const std::vector<MapLandmark>& map,
                            const std::optional<Pose2>& predicted, const Eigen::Matrix3d& predicted_cov,
                            const AssociationOptions& opt) {
  AssociationResult out;
  if (z.empty() || map.empty()) return out;
  // 1. Candidate nodes.
  std::vector<std::pair<int, int>> nodes;
  std::vector<int> cand_per_obs(z.size(), 0), cand_per_map(map.size(), 0);
  if (predicted) {
    const double c = std::cos(predicted->theta), s = std::sin(predicted->theta);
    Eigen::Matrix2d R;
    R << c, -s, s, c;
    for (std::size_t i = 0; i < z.size(); ++i) {
      const Vec2 w = *predicted * z[i].p;
      Eigen::Matrix<double, 2, 3> J;
      J << 1, 0, -s * z[i].p.x() - c * z[i].p.y(), 0, 1, c * z[i].p.x() - s * z[i].p.y();
      const Eigen::Matrix2d Sz = R * z[i].cov * R.transpose() + J * predicted_cov * J.transpose();
      for (std::size_t a = 0; a < map.size(); ++a) {
        const Vec2 d = w - map[a].p;
        if (d.squaredNorm() > 400.0 && d.squaredNorm() > 100.0 * Sz.trace()) continue;  // far: skip the inverse
        Eigen::Matrix2d S = Sz + map[a].cov;
        S.diagonal().array() += opt.gate_floor_m * opt.gate_floor_m / opt.gate_chi2;
        const double m2 = d.dot(S.inverse() * d);
        if (m2 < opt.gate_chi2) {
          nodes.emplace_back(static_cast<int>(i), static_cast<int>(a));
          cand_per_obs[i]++;
          cand_per_map[a]++;
        }
      }
    }
  } else {
    for (std::size_t i = 0; i < z.size(); ++i)
      for (std::size_t a = 0; a < map.size(); ++a) nodes.emplace_back(static_cast<int>(i), static_cast<int>(a));
  }
  out.nodes = nodes.size();
  if (nodes.empty()) return out;
  // 2. Edges: pairwise distance consistency.
  const std::size_t n = nodes.size();
  std::vector<Bits> adj(n, Bits(n));
  for (std::size_t u = 0; u < n; ++u) {
    const auto [i, a] = nodes[u];
    for (std::size_t v = u + 1; v < n; ++v) {
      const auto [j, b] = nodes[v];
      if (i == j || a == b) continue;
      const double dz = (z[i].p - z[j].p).norm(), dm = (map[a].p - map[b].p).norm();
      const double var = variance(z[i].cov) + variance(z[j].cov) + variance(map[a].cov) + variance(map[b].cov);
      if (std::abs(dz - dm) < opt.k_sigma * std::sqrt(var) + opt.tau_floor) {
        adj[u].set(v);
        adj[v].set(u);
      }
    }
  }
  // 3. Maximum clique, retrying without a mirror clique's nodes.
  Bits alive(n);
  for (std::size_t u = 0; u < n; ++u) alive.set(u);
  std::vector<std::pair<int, int>> clique;
  for (int attempt = 0; attempt < 3; ++attempt) {
    CliqueSearch s{adj, opt.node_budget, 0, {}, {}};
    s.run(alive, Bits(n));
    out.budget_exhausted = out.budget_exhausted || s.calls > opt.node_budget;
    clique.clear();
    for (int u : s.best) clique.push_back(nodes[static_cast<std::size_t>(u)]);
    if (!isMirror(clique, z, map, opt)) break;
    out.mirror_rejected = true;
    for (int u : s.best) alive.reset(static_cast<std::size_t>(u));
    clique.clear();
  }
  if (clique.empty()) return out;
  // 4. Rigid-fit verification: drop points whose residual exceeds the gate.
  if (clique.size() >= 2) {
    for (int pass = 0; pass < 2 && clique.size() >= 2; ++pass) {
      std::vector<Vec2> zs, xs;
      for (auto [i, a] : clique) {
        zs.push_back(z[i].p);
        xs.push_back(map[a].p);
      }
      const Pose2 T = procrustes(zs, xs);
      std::vector<std::pair<int, int>> kept;
      for (auto [i, a] : clique) {
        const double var = variance(z[i].cov) + variance(map[a].cov);
        const double tol = opt.k_sigma * std::sqrt(2.0 * var) + opt.tau_floor;
        if ((T * z[i].p - map[a].p).norm() < tol) kept.emplace_back(i, a);
      }
      if (kept.size() == clique.size()) break;
      clique = kept;
    }
  }
  const bool tracking = predicted.has_value();
  if (static_cast<int>(clique.size()) < opt.min_clique) {
    if (!tracking) return out;
    std::vector<std::pair<int, int>> unique;
    for (auto [i, a] : clique)
      if (cand_per_obs[static_cast<std::size_t>(i)] == 1 && cand_per_map[static_cast<std::size_t>(a)] == 1)
        unique.emplace_back(i, a);
    clique = unique;
  }
  out.pairs = clique;
  std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

double localisationQuality(int observed, int matched, double rms_m, double sigma_ref_m) {
  if (observed <= 0 || matched <= 0) return 0.0;
  const double frac = static_cast<double>(matched) / observed;
  const double s = std::max(sigma_ref_m, 1e-6);
  return std::clamp(frac * std::exp(-0.5 * rms_m * rms_m / (s * s)), 0.0, 1.0);
}

std::optional<Relocalisation> relocalise(const std::vector<LandmarkObservation>& z,
                                         const std::vector<MapLandmark>& map, const AssociationOptions& opt) {
  const AssociationResult a = associate(z, map, std::nullopt, Eigen::Matrix3d::Zero(), opt);
  if (static_cast<int>(a.pairs.size()) < std::max(opt.min_clique, 2)) return std::nullopt;
  auto fit = [&](const std::vector<std::pair<int, int>>& pairs, double& rms, double& sigma_ref) {
    std::vector<Vec2> zs, xs;
    double var = 0.0;
    for (auto [i, m] : pairs) {
      zs.push_back(z[static_cast<std::size_t>(i)].p);
      xs.push_back(map[static_cast<std::size_t>(m)].p);
      var += variance(z[static_cast<std::size_t>(i)].cov) + variance(map[static_cast<std::size_t>(m)].cov);
    }
    const Pose2 T = procrustes(zs, xs);
    double ss = 0.0;
    for (std::size_t k = 0; k < zs.size(); ++k) ss += (T * zs[k] - xs[k]).squaredNorm();
    rms = std::sqrt(ss / static_cast<double>(zs.size()));
    sigma_ref = std::sqrt(2.0 * var / static_cast<double>(zs.size()));
    return T;
  };
  Relocalisation r;
  double sigma_ref = 0.0;
  r.map_from_vehicle = fit(a.pairs, r.rms_m, sigma_ref);
  r.matched = static_cast<int>(a.pairs.size());
  r.quality = localisationQuality(static_cast<int>(z.size()), r.matched, r.rms_m, sigma_ref);
  // Ambiguity: search again without the map landmarks of the first clique.
  std::vector<MapLandmark> rest;
  std::vector<bool> used(map.size(), false);
  for (auto [i, m] : a.pairs) used[static_cast<std::size_t>(m)] = true;
  for (std::size_t k = 0; k < map.size(); ++k)
    if (!used[k]) rest.push_back(map[k]);
  const AssociationResult b = associate(z, rest, std::nullopt, Eigen::Matrix3d::Zero(), opt);
  if (b.pairs.size() >= a.pairs.size()) {
    std::vector<std::pair<int, int>> bp;
    // Map indices of `rest` are fine for the fit: use rest's points.
    std::vector<Vec2> zs, xs;
    for (auto [i, m] : b.pairs) {
      zs.push_back(z[static_cast<std::size_t>(i)].p);
      xs.push_back(rest[static_cast<std::size_t>(m)].p);
    }
    const Pose2 T2 = procrustes(zs, xs);
    if ((T2.translation() - r.map_from_vehicle.translation()).norm() > 0.5 ||
        std::abs(angleDiff(T2.theta, r.map_from_vehicle.theta)) > 0.1) {
      r.ambiguous = true;
      r.quality *= 0.5;
    }
  }
  return r;
}

}  // namespace bisnav
