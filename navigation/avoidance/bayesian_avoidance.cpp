#include "navigation/avoidance/bayesian_avoidance.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace bisnav {
namespace {

double gauss(double x, double m, double s) {
  const double z = (x - m) / s;
  return std::exp(-0.5 * z * z) / (s * std::sqrt(2.0 * std::numbers::pi));
}

double logGauss(double x, double m, double s) {
  const double z = (x - m) / s;
  return -0.5 * z * z - std::log(s);
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("avoidance option " + what);
}

}  // namespace

BayesianAvoidance::BayesianAvoidance(const AvoidanceOptions& o) : opt_(o) {
  require(o.sectors >= 1 && o.sectors <= kMaxSectors, "sectors must be in [1, 64]");
  require(o.fov_max > o.fov_min, "fov_max must exceed fov_min");
  require(o.v_max > o.v_min, "v_max must exceed v_min");
  require(o.phi_max > 0.0, "phi_max must be > 0");
  require(o.grid_v >= 2 && o.grid_phi >= 2, "grid_v and grid_phi must be >= 2");
  require(o.display_v >= 2 && o.display_phi >= 2, "display_v and display_phi must be >= 2");
  require(o.model.sigV_min > 0.0 && o.model.sigP_min > 0.0, "model sigma minima must be > 0");
  const auto n = static_cast<std::size_t>(o.sectors);
  models_.reserve(n);
  const double width = (o.fov_max - o.fov_min) / o.sectors;
  for (int i = 0; i < o.sectors; ++i) models_.emplace_back(o.fov_min + (i + 0.5) * width, o.phi_max, o.model);
  last_.assign(n, SectorGaussian{});
  gv_.assign(n * static_cast<std::size_t>(o.grid_v), 0.0);
  gp_.assign(n * static_cast<std::size_t>(o.grid_phi), 0.0);
  row_.assign(static_cast<std::size_t>(o.grid_phi), 0.0);
}

AvoidanceResult BayesianAvoidance::fuse(double vd, double phid, std::span<const double> distances) {
  const int n = opt_.sectors;
  const int nv = opt_.grid_v, np = opt_.grid_phi;
  if (static_cast<int>(distances.size()) != n) {
    // Programmer error in the caller: the stop command is the safe answer.
    return AvoidanceResult{0.0, std::clamp(phid, -opt_.phi_max, opt_.phi_max), 0.0, -1};
  }
  for (int i = 0; i < n; ++i) {
    double d = distances[static_cast<std::size_t>(i)];
    if (!std::isfinite(d) || d < 0.0) d = 0.0;
    last_[static_cast<std::size_t>(i)] = models_[static_cast<std::size_t>(i)].evaluate(vd, phid, d);
  }
  AvoidanceResult best;
  if (opt_.fusion == FusionKind::kProduct) {
    // Product of separable Gaussians: argmax V and argmax Phi independently (sum of logs).
    double bv = -1e300, bp = -1e300;
    int ia = 0, ib = 0;
    for (int a = 0; a < nv; ++a) {
      double s = 0.0;
      for (const auto& g : last_) s += logGauss(gridV(a), g.mu_v, g.sigma_v);
      if (s > bv) { bv = s; ia = a; }
    }
    for (int b = 0; b < np; ++b) {
      double s = 0.0;
      for (const auto& g : last_) s += logGauss(gridPhi(b), g.mu_phi, g.sigma_phi);
      if (s > bp) { bp = s; ib = b; }
    }
    best.v = gridV(ia);
    best.phi = gridPhi(ib);
    best.density = std::exp(bv + bp);
    return best;
  }
  for (int i = 0; i < n; ++i) {
    const auto& g = last_[static_cast<std::size_t>(i)];
    double* gv = &gv_[static_cast<std::size_t>(i) * static_cast<std::size_t>(nv)];
    double* gp = &gp_[static_cast<std::size_t>(i) * static_cast<std::size_t>(np)];
    for (int a = 0; a < nv; ++a) gv[a] = gauss(gridV(a), g.mu_v, g.sigma_v) / n;
    for (int b = 0; b < np; ++b) gp[b] = gauss(gridPhi(b), g.mu_phi, g.sigma_phi);
  }
  double best_val = -1.0;
  int ia = 0, ib = 0;
  for (int a = 0; a < nv; ++a) {
    std::fill(row_.begin(), row_.end(), 0.0);
    for (int i = 0; i < n; ++i) {
      const double wv = gv_[static_cast<std::size_t>(i) * static_cast<std::size_t>(nv) + static_cast<std::size_t>(a)];
      if (wv == 0.0) continue;
      const double* gp = &gp_[static_cast<std::size_t>(i) * static_cast<std::size_t>(np)];
      for (int b = 0; b < np; ++b) row_[static_cast<std::size_t>(b)] += wv * gp[b];
    }
    for (int b = 0; b < np; ++b) {
      // First maximum in scan order (V, then Phi), as oa.py; values equal to 1e-12 relative (the two peaks of a
      // symmetric corridor, which differ only by rounding) are ties, so the choice is deterministic.
      if (row_[static_cast<std::size_t>(b)] > best_val * (1.0 + 1e-12)) {
        best_val = row_[static_cast<std::size_t>(b)];
        ia = a;
        ib = b;
      }
    }
  }
  best.v = gridV(ia);
  best.phi = gridPhi(ib);
  best.density = best_val;
  if (opt_.refine) {
    // Vertex of the parabola through three neighbouring values, on each axis (interior cells only).
    auto vertex = [](double lo, double mid, double hi) {
      const double den = lo - 2.0 * mid + hi;
      return den < 0.0 ? std::clamp(0.5 * (lo - hi) / den, -0.5, 0.5) : 0.0;
    };
    const double dv = (opt_.v_max - opt_.v_min) / (nv - 1), dp = 2.0 * opt_.phi_max / (np - 1);
    if (ia > 0 && ia + 1 < nv)
      best.v += dv * vertex(density(best.v - dv, best.phi), best_val, density(best.v + dv, best.phi));
    if (ib > 0 && ib + 1 < np)
      best.phi += dp * vertex(density(gridV(ia), best.phi - dp), best_val, density(gridV(ia), best.phi + dp));
  }
  if (opt_.polish) {
    // Fixed point of grad p = 0 for a mixture of axis-aligned Gaussians, started at the grid argmax:
    //   x <- sum_i r_i(x) mu_i / s_i^2  /  sum_i r_i(x) / s_i^2   per axis, r_i = the i-th component at x.
    // Accepted only while it stays within one grid cell of the argmax and does not lower the density,
    // so it cannot jump to another mode; when every component has the same mean (free space) the
    // result is exactly the desired command instead of its nearest grid node.
    const double dv = (opt_.v_max - opt_.v_min) / (nv - 1), dp = 2.0 * opt_.phi_max / (np - 1);
    const double v0 = best.v, p0 = best.phi;
    double v = v0, p = p0, dens = density(v, p);
    for (int it = 0; it < 8; ++it) {
      double nv_num = 0.0, nv_den = 0.0, np_num = 0.0, np_den = 0.0;
      for (const auto& g : last_) {
        const double r = gauss(v, g.mu_v, g.sigma_v) * gauss(p, g.mu_phi, g.sigma_phi);
        const double lv = r / (g.sigma_v * g.sigma_v), lp = r / (g.sigma_phi * g.sigma_phi);
        nv_num += lv * g.mu_v;
        nv_den += lv;
        np_num += lp * g.mu_phi;
        np_den += lp;
      }
      if (!(nv_den > 0.0) || !(np_den > 0.0)) break;
      const double vn = std::clamp(nv_num / nv_den, v0 - dv, v0 + dv);
      const double pn = std::clamp(np_num / np_den, p0 - dp, p0 + dp);
      const double dn = density(vn, pn);
      if (dn < dens) break;
      const bool moved = std::fabs(vn - v) > 1e-9 || std::fabs(pn - p) > 1e-9;
      v = vn;
      p = pn;
      dens = dn;
      if (!moved) break;
    }
    best.v = std::clamp(v, opt_.v_min, opt_.v_max);
    best.phi = std::clamp(p, -opt_.phi_max, opt_.phi_max);
    best.density = dens;
  }
  double wmax = -1.0;
  for (int i = 0; i < n; ++i) {
    const double w = gv_[static_cast<std::size_t>(i) * static_cast<std::size_t>(nv) + static_cast<std::size_t>(ia)] *
                     gp_[static_cast<std::size_t>(i) * static_cast<std::size_t>(np) + static_cast<std::size_t>(ib)];
    if (w > wmax) { wmax = w; best.winner = i; }
  }
  return best;
}

double BayesianAvoidance::density(double v, double phi) const {
  if (opt_.fusion == FusionKind::kProduct) {
    double s = 0.0;
    const double log_norm = std::log(2.0 * std::numbers::pi);
    for (const auto& g : last_) s += logGauss(v, g.mu_v, g.sigma_v) + logGauss(phi, g.mu_phi, g.sigma_phi) - log_norm;
    return std::exp(s);
  }
  double s = 0.0;
  for (const auto& g : last_) s += gauss(v, g.mu_v, g.sigma_v) * gauss(phi, g.mu_phi, g.sigma_phi);
  return s / opt_.sectors;
}

DistributionGrid BayesianAvoidance::makeDisplayGrid() const {
  DistributionGrid g;
  g.v_cells = opt_.display_v;
  g.phi_cells = opt_.display_phi;
  g.v_min = opt_.v_min;
  g.v_max = opt_.v_max;
  g.phi_min = -opt_.phi_max;
  g.phi_max = opt_.phi_max;
  g.values.assign(static_cast<std::size_t>(g.v_cells) * static_cast<std::size_t>(g.phi_cells), 0.0f);
  return g;
}

void BayesianAvoidance::fusedGrid(DistributionGrid& out) const {
  if (out.v_cells < 2 || out.phi_cells < 2 ||
      out.values.size() != static_cast<std::size_t>(out.v_cells) * static_cast<std::size_t>(out.phi_cells))
    return;
  double vmax = 0.0;
  for (int a = 0; a < out.v_cells; ++a) {
    const double v = out.v_min + (out.v_max - out.v_min) * a / (out.v_cells - 1);
    for (int b = 0; b < out.phi_cells; ++b) {
      const double p = out.phi_min + (out.phi_max - out.phi_min) * b / (out.phi_cells - 1);
      const double d = density(v, p);
      out.values[static_cast<std::size_t>(a) * static_cast<std::size_t>(out.phi_cells) + static_cast<std::size_t>(b)] =
          static_cast<float>(d);
      vmax = std::max(vmax, d);
    }
  }
  if (vmax > 0.0)
    for (auto& x : out.values) x = static_cast<float>(x / vmax);
}

}  // namespace bisnav
