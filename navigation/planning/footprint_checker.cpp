// Footprint covered by discs, checked against the DistanceField (issue 5, deliverable 3).
#include <algorithm>
#include <cmath>
#include <limits>

#include "navigation/planning/planner.hpp"

namespace bisnav {

FootprintChecker::FootprintChecker(std::shared_ptr<const VehicleModel> model,
                                   std::shared_ptr<const DistanceField> field, double safety_margin_m)
    : model_(std::move(model)), field_(std::move(field)), margin_(safety_margin_m) {
  std::vector<Vec2> poly = model_ ? model_->params().footprint : std::vector<Vec2>{};
  if (poly.size() < 3) poly = VehicleParams::rectangle(model_ ? model_->wheelbase() : 1.2, 0.35, 0.35, 1.2);
  // Points on the polygon's boundary, spaced <= 0.1 m (or 2 cells), each the centre of a small disc
  // of radius spacing / 2: the discs cover the boundary band, so a free boundary means a free
  // footprint (an obstacle cannot appear inside without crossing it; the start pose's interior is
  // checked by the planner's corridor test). Overshoot beyond the polygon <= spacing / 2. (Large
  // discs on the long axis were tried first: they overshoot the ends by ~W/2 and made tight TPCAP
  // slots look occupied.)
  const double res = field_ ? field_->geometry.resolution : 0.05;
  const double spacing = std::max(0.1, 2.0 * res);
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 0; k < n; ++k) centres_.push_back(a + (b - a) * (static_cast<double>(k) / n));
  }
  // Interior points too (a coarse lattice), so an obstacle inside a start pose is seen.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Vec2& p : poly) {
    xmin = std::min(xmin, p.x()); xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y());
  }
  const double in = 0.5 * std::min(xmax - xmin, ymax - ymin);
  for (double x = xmin + in; x <= xmax - in + 1e-9; x += std::max(in, 0.1)) centres_.emplace_back(x, 0.5 * (ymin + ymax));
  radius_ = 0.5 * spacing;
}

double FootprintChecker::clearance(const Pose2& pose) const {
  if (!field_ || field_->geometry.cells() == 0) return -radius_;
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) return -radius_;
  double c = std::numeric_limits<double>::infinity();
  const double co = std::cos(pose.theta), si = std::sin(pose.theta);  // once, not per disc
  for (const Vec2& d : centres_) {
    const Vec2 p(pose.x + co * d.x() - si * d.y(), pose.y + si * d.x() + co * d.y());
    c = std::min(c, field_->at(p) - radius_);
  }
  return c;
}

}  // namespace bisnav
