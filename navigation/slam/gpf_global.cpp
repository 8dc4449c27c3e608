// Geometric Projection Filter: projection over the whole landmark graph, amortised (see gpf.hpp;
// tech-notes §5 step 4 applied to every landmark, [DESIGN]).
//
// The in-view projection (gpf_projection.cpp) holds every landmark out of view fixed, so a loop
// closure can only reshape the few landmarks in view and the drift of the first pass stays in the
// rest of the map. Here the same weighted least-squares problem,
//   min_X  sum_pairs (|x_a - x_b| - d_ab)^2 / P_ab  +  sum_triplets wrap(ang_a(x_b, x_c) - a_abc)^2 / P_abc,
// is improved over ALL constrained landmarks by a bounded number of damped Gauss-Newton
// (Levenberg-Marquardt) iterations per update, warm-started from the current map: one sparse
// factorisation of a 2n x 2n matrix per iteration (n = landmarks, the pattern is the landmark
// graph). A closure's correction therefore reaches the whole loop within a few scans, with bounded
// work per scan. Gauge: the constraints are invariant to rigid motions; the Marquardt damping
// (lambda * diag(H)) gives the step the smallest weighted motion, so the map frame does not drift.
#include <algorithm>
#include <cmath>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include "navigation/slam/gpf.hpp"

namespace bisnav {

void GeometricProjectionFilter::relaxGlobal(int iterations) {
  if (iterations <= 0) return;
  std::vector<int> var_of(lms_.size(), -1);
  std::vector<int> slots;
  for (std::size_t s = 0; s < lms_.size(); ++s) {
    if (!lms_[s].alive || lms_[s].constraints.empty()) continue;
    var_of[s] = static_cast<int>(slots.size());
    slots.push_back(static_cast<int>(s));
  }
  const int nv = static_cast<int>(slots.size());
  if (nv < 3) return;
  std::vector<std::uint32_t> cs;
  cs.reserve(cons_.size());
  for (std::uint32_t ci = 0; ci < cons_.size(); ++ci)
    if (cons_[ci].alive) cs.push_back(ci);
  if (cs.empty()) return;

  auto cost = [&]() {
    double c2 = 0.0;
    for (std::uint32_t ci : cs) {
      const double r = residual(cons_[ci], nullptr);
      c2 += r * r / cons_[ci].v;
    }
    return c2;
  };
  const int n = 2 * nv;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(cs.size() * 36 + static_cast<std::size_t>(n));
  Eigen::VectorXd g(n), diag(n);
  Eigen::SparseMatrix<double> H(n, n);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  std::vector<Vec2> before(static_cast<std::size_t>(nv));
  double c_old = cost();
  bool analysed = false;
  for (int it = 0; it < iterations; ++it) {
    trip.clear();
    g.setZero();
    diag.setZero();
    for (std::uint32_t ci : cs) {
      const Constraint& c = cons_[ci];
      Vec2 grad[3] = {Vec2::Zero(), Vec2::Zero(), Vec2::Zero()};
      const double r = residual(c, grad);
      const double w = 1.0 / c.v;
      const int idx[3] = {c.a, c.b, c.c};
      const int m = c.c < 0 ? 2 : 3;
      for (int p = 0; p < m; ++p) {
        const int vp = var_of[static_cast<std::size_t>(idx[p])];
        g.segment<2>(2 * vp) += w * r * grad[p];
        for (int q = 0; q < m; ++q) {
          const int vq = var_of[static_cast<std::size_t>(idx[q])];
          if (vq > vp) continue;  // lower triangle only (SimplicialLDLT reads Lower)
          const Eigen::Matrix2d blk = w * grad[p] * grad[q].transpose();
          for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
              if (vq == vp && j > i) continue;
              trip.emplace_back(2 * vp + i, 2 * vq + j, blk(i, j));
              if (vq == vp && i == j) diag(2 * vp + i) += blk(i, j);
            }
        }
      }
    }
    const double floor = 1e-9 * std::max(diag.mean(), 1e-12);
    for (int i = 0; i < n; ++i) trip.emplace_back(i, i, global_lambda_ * diag(i) + floor);
    H.setFromTriplets(trip.begin(), trip.end());
    if (!analysed) {
      solver.analyzePattern(H);
      analysed = true;
    }
    solver.factorize(H);
    if (solver.info() != Eigen::Success) {
      global_lambda_ = std::min(global_lambda_ * 10.0, 1e3);
      break;
    }
    const Eigen::VectorXd dx = solver.solve(-g);
    if (!dx.allFinite()) break;
    for (int k = 0; k < nv; ++k) {
      Landmark& l = lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])];
      before[static_cast<std::size_t>(k)] = l.p;
      l.p += dx.segment<2>(2 * k);
    }
    const double c_new = cost();
    if (!(c_new <= c_old)) {
      for (int k = 0; k < nv; ++k)
        lms_[static_cast<std::size_t>(slots[static_cast<std::size_t>(k)])].p = before[static_cast<std::size_t>(k)];
      global_lambda_ = std::min(global_lambda_ * 10.0, 1e3);
      continue;
    }
    global_lambda_ = std::max(global_lambda_ / 3.0, 1e-6);
    c_old = c_new;
    if (dx.lpNorm<Eigen::Infinity>() < 1e-6) break;
  }
}

}  // namespace bisnav
