// Continuous-curvature realisation of an RS-like word (see cc_path.hpp; tech-notes §6.2 mitigation).
#include "navigation/planning/cc_path.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "navigation/core/angle.hpp"

namespace bisnav {

std::vector<CurvatureSegment> mergeWord(const std::vector<CurvatureSegment>& word) {
  std::vector<CurvatureSegment> out;
  for (const CurvatureSegment& s : word) {
    if (!(s.length > 1e-12)) continue;
    if (!out.empty() && out.back().dir == s.dir && std::abs(out.back().kappa - s.kappa) < 1e-12)
      out.back().length += s.length;
    else
      out.push_back(s);
  }
  return out;
}

namespace {

// kappa(u) of the construction and its derivative, for a fixed word.
class Profile {
 public:
  Profile(std::vector<CurvatureSegment> w, double k1, double k2, double width) : w_(std::move(w)), k1_(k1), k2_(k2) {
    b_.assign(w_.size() + 1, 0.0);
    f_.assign(w_.size() + 1, 0.0);
    for (std::size_t i = 0; i < w_.size(); ++i) {
      b_[i + 1] = b_[i] + w_[i].length;
      f_[i + 1] = f_[i] + w_[i].kappa * w_[i].length;
    }
    u_ = b_.back();
    w_box_ = width;
    w_end_ = std::min(width, u_);
    a_ = k1 - avg(0.0);
    c_ = k2 - avg(u_);
  }
  double length() const { return u_; }
  // Integral of (kappa - c) over [ua, ub]: the turning the smoothing adds there.
  double turnExcess(double ua, double ub) const {
    const int n = std::max(2, 2 * static_cast<int>(std::ceil((ub - ua) / 0.004)));
    const double h = (ub - ua) / n;
    double acc = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double uu = ua + i * h, wgt = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      acc += wgt * kappa(uu);
    }
    return acc * h / 3.0 - (bigF(ub) - bigF(ua));
  }
  double kappa(double u) const {
    double k = avg(u);
    if (w_end_ > 0) {
      k += a_ * std::max(0.0, 1.0 - u / w_end_);
      k += c_ * std::max(0.0, 1.0 - (u_ - u) / w_end_);
    }
    return k;
  }
  double dkappa(double u) const {
    double d = (c(u + 0.5 * w_box_) - c(u - 0.5 * w_box_)) / w_box_;
    if (w_end_ > 0) {
      if (u < w_end_) d -= a_ / w_end_;
      if (u > u_ - w_end_) d += c_ / w_end_;
    }
    return d;
  }

 private:
  double c(double u) const {
    if (u < 0) return k1_;
    if (u >= u_) return k2_;
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(b_.begin(), b_.end(), u) - b_.begin()) - 1;
    return w_[std::min(i, w_.size() - 1)].kappa;
  }
  double bigF(double u) const {  // integral of the extended c from 0 to u
    if (u <= 0) return k1_ * u;
    if (u >= u_) return f_.back() + k2_ * (u - u_);
    const std::size_t i = static_cast<std::size_t>(std::upper_bound(b_.begin(), b_.end(), u) - b_.begin()) - 1;
    const std::size_t k = std::min(i, w_.size() - 1);
    return f_[k] + w_[k].kappa * (u - b_[k]);
  }
  double avg(double u) const { return (bigF(u + 0.5 * w_box_) - bigF(u - 0.5 * w_box_)) / w_box_; }

  std::vector<CurvatureSegment> w_;
  std::vector<double> b_, f_;
  double k1_, k2_, u_ = 0, w_box_ = 1, w_end_ = 0, a_ = 0, c_ = 0;
};

struct Integrated {
  std::vector<FlatPoint> pts;
  std::vector<std::size_t> mid;  // index of each segment's middle sample
};

// Integrates the word run by run (a run = maximal same-direction part). Each run has its own
// smoothed profile whose end curvatures are pinned: kappa1 / kappa2 at the path's ends, and at a
// cusp the mean of the two adjacent RS curvatures (the car stands there; kappa is continuous).
// Smoothing inside a run keeps the run's total turning; only the pinned ends perturb it.
Integrated integrate(const FlatConfig& q1, double kappa2, const std::vector<CurvatureSegment>& w, double width,
                     double step) {
  Integrated r;
  double x = q1.x, y = q1.y, th = q1.tau, u0 = 0.0;
  std::size_t i = 0;
  double k_in = q1.kappa;
  while (i < w.size()) {
    std::size_t j = i;
    while (j + 1 < w.size() && w[j + 1].dir == w[i].dir) ++j;
    // At a cusp kappa takes the level of the shorter adjacent segment: the transition is made
    // on the longer one, so a short manoeuvre keeps a constant curvature.
    const double k_out = j + 1 >= w.size() ? kappa2
                         : (w[j].length < w[j + 1].length ? w[j].kappa : w[j + 1].kappa);
    const Profile prof(std::vector<CurvatureSegment>(w.begin() + static_cast<std::ptrdiff_t>(i),
                                                     w.begin() + static_cast<std::ptrdiff_t>(j) + 1),
                       k_in, k_out, width);
    const int d = w[i].dir;
    {
      FlatPoint f;
      f.p = Vec2(x, y);
      f.tau = th;
      f.kappa = prof.kappa(0.0);
      f.dkappa_ds = prof.dkappa(1e-12);
      f.s = u0;
      f.dir = d;
      r.pts.push_back(f);
    }
    double u = 0.0;
    for (std::size_t k = i; k <= j; ++k) {
      const int n = std::max(1, static_cast<int>(std::ceil(w[k].length / step)));
      const double h = w[k].length / n;
      for (int m = 0; m < n; ++m) {
        const double ka = prof.kappa(u), km = prof.kappa(u + 0.5 * h), kb = prof.kappa(u + h);
        const double thm = th + d * 0.25 * h * (ka + km);
        const double th1 = th + d * h * (ka + 4 * km + kb) / 6.0;
        x += d * h * (std::cos(th) + 4 * std::cos(thm) + std::cos(th1)) / 6.0;
        y += d * h * (std::sin(th) + 4 * std::sin(thm) + std::sin(th1)) / 6.0;
        th = th1;
        u += h;
        if (m == n / 2) r.mid.push_back(r.pts.size());
        FlatPoint f;
        f.p = Vec2(x, y);
        f.tau = th;
        f.kappa = kb;
        f.dkappa_ds = prof.dkappa(u - 1e-12);
        f.s = u0 + u;
        f.dir = d;
        r.pts.push_back(f);
      }
    }
    u0 += u;
    k_in = k_out;
    i = j + 1;
  }
  return r;
}

}  // namespace

std::vector<FlatPoint> ccRealise(const FlatConfig& q1, const FlatConfig& q2, std::vector<CurvatureSegment> word,
                                 const CcOptions& o) {
  word = mergeWord(word);
  std::vector<FlatPoint> none;
  const double dpos = std::hypot(q2.x - q1.x, q2.y - q1.y), dth = std::abs(angleDiff(q2.tau, q1.tau));
  if (word.empty()) {
    if (dpos < 1e-9 && dth < 1e-9 && std::abs(q2.kappa - q1.kappa) < 1e-12) {
      FlatPoint f;
      f.p = Vec2(q1.x, q1.y);
      f.tau = q1.tau;
      f.kappa = q1.kappa;
      return {f, f};
    }
    return none;
  }
  const double width = 1.5 * (o.kappa_max + o.word_kappa) / std::max(o.sigma_max, 1e-9);
  const double step = std::max(o.step, 1e-4);
  // Newton first on a coarse integration (Simpson's rule, error ~1e-8 at 5 cm), then on the fine
  // one: the fine pass only removes that last difference (one or two iterations). 4-5x faster.
  double max_len = 0.0;  // a diverging Newton iteration blows the lengths up: stop it early
  for (const CurvatureSegment& sg : word) max_len += sg.length;
  max_len = 2.0 * max_len + 2.0 * width + 1.0;
  const double coarse = std::max(step, 0.05);
  double h = coarse;
  double prev_err = 1e300;
  for (int it = 0; it <= o.max_iterations; ++it) {
    Integrated r = integrate(q1, q2.kappa, word, width, h);
    const FlatPoint& e = r.pts.back();
    const Eigen::Vector3d err(q2.x - e.p.x(), q2.y - e.p.y(), angleDiff(q2.tau, e.tau));
    const double err_n = err.head<2>().norm() + std::abs(err.z());
    // Gauss-Newton on this problem converges fast or not at all: give up when the error grows.
    if (it >= 6 && err_n > prev_err && err_n > 1e-6) break;
    prev_err = err_n;
    if (h > step && err.head<2>().norm() < 1e-7 && std::abs(err.z()) < 1e-7) {
      h = step;  // converged on the coarse integration: finish on the fine one
      prev_err = 1e300;
      continue;
    }
    if (h <= step && err.head<2>().norm() < 1e-9 && std::abs(err.z()) < 1e-9) {
      for (const FlatPoint& f : r.pts) {
        if (std::abs(f.kappa) > o.kappa_max * (1 + 1e-9) + 1e-12 ||
            std::abs(f.dkappa_ds) > o.sigma_max * (1 + 1e-6) + 1e-9) {
          return none;
        }
      }
      for (FlatPoint& f : r.pts) f.tau = wrapAngle(f.tau);
      FlatPoint& last = r.pts.back();
      last.p = Vec2(q2.x, q2.y);
      last.tau = wrapAngle(q2.tau);
      last.kappa = q2.kappa;
      return std::move(r.pts);
    }
    if (it == o.max_iterations) break;
    // Weighted minimum-norm Gauss-Newton step on the lengths.
    const std::size_t n = word.size();
    Eigen::MatrixXd jac(3, static_cast<Eigen::Index>(n));
    Eigen::VectorXd wt(static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) {
      const FlatPoint& m = r.pts[std::min(r.mid[i], r.pts.size() - 1)];
      const double d = word[i].dir, k = m.kappa;
      const auto c = static_cast<Eigen::Index>(i);
      jac(0, c) = d * (std::cos(m.tau) - k * (e.p.y() - m.p.y()));
      jac(1, c) = d * (std::sin(m.tau) + k * (e.p.x() - m.p.x()));
      jac(2, c) = d * k;
      wt(c) = word[i].length + 0.05;
    }
    const Eigen::MatrixXd jw = jac * wt.asDiagonal();
    Eigen::Matrix3d a = jw * jac.transpose();
    a += 1e-12 * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d lam = a.ldlt().solve(err);
    if (!lam.allFinite()) return none;
    const Eigen::VectorXd dl = jw.transpose() * lam;
    for (std::size_t i = 0; i < n; ++i) word[i].length = std::max(0.0, word[i].length + dl(static_cast<Eigen::Index>(i)));
    // Keep the word's structure (no merge) so that the Jacobian columns stay aligned.
    if (std::all_of(word.begin(), word.end(), [](const CurvatureSegment& s) { return s.length <= 0.0; })) return none;
    double total = 0.0;
    for (const CurvatureSegment& sg : word) total += sg.length;
    if (!(total <= max_len)) return none;
    std::vector<CurvatureSegment> pos;
    for (const CurvatureSegment& s : word) if (s.length > 0.0) pos.push_back(s);
    word = std::move(pos);
  }
  return none;
}

}  // namespace bisnav
