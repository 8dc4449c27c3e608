// Limits and certified footprint clearance in the flat space (see internal/local_planner.hpp).
#include "navigation/planning/internal/local_planner.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav::planning_internal {

LocalPlanner::LocalPlanner(const VehicleModel& model, const FootprintChecker& checker, const PlannerOptions& o)
    : model_(model), checker_(checker) {
  kappa_max_ = o.kappa_margin * model.kappaMax();
  const double phi_rate = o.phi_rate_max > 0 ? o.phi_rate_max : model.params().limits.phi_rate_max;
  // Bound on d kappa / d s from phi_dot_max at the planned transition speed PlannerOptions::sharpness_speed_mps (issue 5, deliverable 1);
  // the speed profile then slows down wherever kappa changes quickly.
  dkappa_max_ = model.flat(0.0).dkappa * phi_rate / std::max(o.sharpness_speed_mps, 1e-3);
  step_ = std::clamp(o.check_step_m, 0.005, 0.05);
  margin_ = o.safety_margin_m;
  allow_reverse_ = o.allow_reverse;
  // Largest distance from H to the footprint (bounds how far a body point moves per rotation).
  const Vec2 h = model.flatPointBody(0.0);
  radius_ = 0.0;
  for (const Vec2& c : model.params().footprint) radius_ = std::max(radius_, (c - h).norm());
  if (radius_ <= 0.0) radius_ = 2.0;
  // H's displacement in the body frame per unit of kappa (finite differences over the steering
  // range), plus the footprint's rotation about H is covered by radius_ * |dtau|.
  {
    const double pm = model.params().limits.phi_max;
    const int n = 64;
    for (int i = 0; i < n; ++i) {
      const double p0 = -pm + 2.0 * pm * i / n, p1 = -pm + 2.0 * pm * (i + 1) / n;
      const double dk = std::abs(model.flat(p1).kappa - model.flat(p0).kappa);
      if (dk > 1e-12) shift_per_kappa_ = std::max(shift_per_kappa_, (model.flatPointBody(p1) - model.flatPointBody(p0)).norm() / dk);
    }
    shift_per_kappa_ *= 1.05;  // finite-difference safety
  }
  // Bounding circles along the long axis (about one per car width), each covering the checker's
  // discs nearest to it.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Vec2& d : checker_.discCentres()) {
    xmin = std::min(xmin, d.x()); xmax = std::max(xmax, d.x());
    ymin = std::min(ymin, d.y()); ymax = std::max(ymax, d.y());
  }
  if (checker_.discCentres().empty()) return;
  const double lx = xmax - xmin, ly = ymax - ymin;
  const int n = std::clamp(static_cast<int>(std::ceil(std::max(lx, ly) / std::max(1e-3, std::min(lx, ly)))), 1, 6);
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n;
    circles_.push_back(lx >= ly ? Vec2(xmin + u * lx, 0.5 * (ymin + ymax)) : Vec2(0.5 * (xmin + xmax), ymin + u * ly));
  }
  circle_r_.assign(circles_.size(), 0.0);
  for (const Vec2& d : checker_.discCentres()) {
    std::size_t b = 0;
    for (std::size_t i = 1; i < circles_.size(); ++i)
      if ((d - circles_[i]).norm() < (d - circles_[b]).norm()) b = i;
    // The bilinear interpolation of the distance samples is Lipschitz with constant <= sqrt(2).
    circle_r_[b] = std::max(circle_r_[b], kFieldLipschitz * (d - circles_[b]).norm() + checker_.discRadius());
  }
}

double LocalPlanner::clearance(const FlatConfig& q) const {
  const Pose2 pose = poseOf(q);
  const DistanceField& f = checker_.field();
  double lb = 1e300;
  const double co = std::cos(pose.theta), si = std::sin(pose.theta);
  for (std::size_t i = 0; i < circles_.size(); ++i) {
    const Vec2& d = circles_[i];
    lb = std::min(lb, f.at(Vec2(pose.x + co * d.x() - si * d.y(), pose.y + si * d.x() + co * d.y())) - circle_r_[i]);
  }
  if (lb >= margin_ && std::isfinite(lb)) return lb;
  return checker_.clearance(pose);
}

}  // namespace bisnav::planning_internal
