// Per-disc certified footprint sweep (see internal/disc_sweep.hpp).
#include "navigation/planning/internal/disc_sweep.hpp"

#include <algorithm>
#include <limits>

namespace bisnav::planning_internal {

DiscSweep::DiscSweep(const LocalPlanner& lp, double margin, double min_step)
    : lp_(lp), field_(lp.checker().field()), margin_(margin), min_step_(min_step), disc_r_(lp.checker().discRadius()) {
  const VehicleModel& m = lp.model();
  const Vec2 h0 = m.flatPointBody(0.0);
  // H's largest offset in the body frame over the steering range (0 for a car whose flat output is
  // a fixed body point).
  double h_off = 0.0;
  const double pm = m.params().limits.phi_max;
  for (int i = 0; i <= 64; ++i) h_off = std::max(h_off, (m.flatPointBody(-pm + 2.0 * pm * i / 64) - h0).norm());
  for (const Vec2& d : lp.checker().discCentres()) {
    bx_.push_back(d.x());
    by_.push_back(d.y());
    r_.push_back((d - h0).norm() + 1.05 * h_off);
  }
  for (const double r : r_) r_max_ = std::max(r_max_, r);
  val_.assign(bx_.size(), -std::numeric_limits<double>::infinity());
  moved_.assign(bx_.size(), 0.0);
  budget_.assign(bx_.size(), 0.0);
  rate_.assign(bx_.size(), 0.0);
  t_.assign(bx_.size(), 0.0);
  e_.assign(bx_.size(), 0.0);
  cand_.reserve(bx_.size());
  // Inscribed discs along the long axis of the footprint's bounding box: radius = the distance to
  // the nearest polygon edge (the centres lie inside a convex car outline), less 2 cells.
  const std::vector<Vec2>& poly = m.params().footprint;
  if (poly.size() >= 3) {
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const Vec2& p : poly) {
      xmin = std::min(xmin, p.x()); xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y());
    }
    const double half = 0.5 * std::min(xmax - xmin, ymax - ymin), ym = 0.5 * (ymin + ymax), xm = 0.5 * (xmin + xmax);
    const bool along_x = xmax - xmin >= ymax - ymin;
    for (int k = 0; k < 3; ++k) {
      const double u = k == 0 ? 0.0 : k == 1 ? 0.5 : 1.0;
      const Vec2 c = along_x ? Vec2(xmin + half + u * (xmax - xmin - 2 * half), ym) : Vec2(xm, ymin + half + u * (ymax - ymin - 2 * half));
      double r = 1e300;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()], ab = b - a;
        const double t = std::clamp((c - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
        r = std::min(r, (a + t * ab - c).norm());
      }
      r -= 2.0 * field_.geometry.resolution;
      if (r > 0.0) {
        in_c_.push_back(c);
        in_r_.push_back(r);
      }
    }
  }
}

bool DiscSweep::surelyInside(const FlatConfig& q) const {
  const Pose2 pose = lp_.poseOf(q);
  const double co = std::cos(pose.theta), si = std::sin(pose.theta);
  for (std::size_t i = 0; i < in_c_.size(); ++i) {
    const Vec2& c = in_c_[i];
    if (field_.at(Vec2(pose.x + co * c.x() - si * c.y(), pose.y + si * c.x() + co * c.y())) < in_r_[i]) return true;
  }
  return false;
}

bool DiscSweep::evaluate(const FlatConfig& q, double threshold) {
  flush();
  min_left_ = -1.0;
  ++poses_;
  const Pose2 pose = lp_.poseOf(q);
  const double co = std::cos(pose.theta), si = std::sin(pose.theta);
  bool ok = true;
  for (std::size_t i = 0; i < val_.size(); ++i) {
    if (left(i) > threshold) continue;
    ++lookups_;
    const double v = field_.at(Vec2(pose.x + co * bx_[i] - si * by_[i], pose.y + si * bx_[i] + co * by_[i])) - disc_r_;
    set(i, v);
    if (!(v >= margin_)) ok = false;  // keep going: the state stays consistent for lowerBound()
  }
  return ok;
}

bool DiscSweep::reset(const FlatConfig& q) {
  std::fill(moved_.begin(), moved_.end(), 0.0);
  pend_a_ = pend_b_ = 0.0;
  std::fill(val_.begin(), val_.end(), -std::numeric_limits<double>::infinity());
  std::fill(budget_.begin(), budget_.end(), 0.0);
  return evaluate(q, std::numeric_limits<double>::infinity());
}

void DiscSweep::copyState(const DiscSweep& other) {
  std::copy(other.val_.begin(), other.val_.end(), val_.begin());
  std::copy(other.moved_.begin(), other.moved_.end(), moved_.begin());
  std::copy(other.budget_.begin(), other.budget_.end(), budget_.begin());
  pend_a_ = other.pend_a_;
  pend_b_ = other.pend_b_;
  min_left_ = other.min_left_;
}

bool DiscSweep::settle(const FlatConfig& q) {
  // Discs whose certified value v - sqrt2 m fell below the margin (on the kSweepMinStep floor).
  flush();
  min_left_ = -1.0;
  const Pose2 pose = lp_.poseOf(q);
  const double co = std::cos(pose.theta), si = std::sin(pose.theta);
  bool ok = true;
  for (std::size_t i = 0; i < val_.size(); ++i) {
    if (val_[i] - kFieldLipschitz * moved_[i] >= margin_) continue;
    ++lookups_;
    const double v = field_.at(Vec2(pose.x + co * bx_[i] - si * by_[i], pose.y + si * bx_[i] + co * by_[i])) - disc_r_;
    set(i, v);
    if (!(v >= margin_)) ok = false;
  }
  return ok;
}

double DiscSweep::lowerBound() {
  flush();
  double lb = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < val_.size(); ++i) lb = std::min(lb, val_[i] - kFieldLipschitz * moved_[i]);
  return lb;
}

}  // namespace bisnav::planning_internal
