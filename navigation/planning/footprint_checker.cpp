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
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Vec2& p : poly) {
    xmin = std::min(xmin, p.x()); xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y());
  }
  // Discs on the bounding box's long axis, spaced so that the radius exceeds the half width by
  // at most ~5 cm: (d/2)^2 <= (w/2 + 0.05)^2 - (w/2)^2.
  const double len = xmax - xmin, w = ymax - ymin, yc = 0.5 * (ymin + ymax);
  const double d_max = 2.0 * std::sqrt(0.05 * w + 0.0025);
  const int n = std::max(1, static_cast<int>(std::ceil(len / d_max)));
  const double d = len / n;
  radius_ = std::sqrt(0.25 * d * d + 0.25 * w * w);
  for (int i = 0; i < n; ++i) centres_.emplace_back(xmin + (i + 0.5) * d, yc);
}

double FootprintChecker::clearance(const Pose2& pose) const {
  if (!field_ || field_->geometry.cells() == 0) return -radius_;
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) return -radius_;
  double c = std::numeric_limits<double>::infinity();
  for (const Vec2& b : centres_) {
    const Vec2 p = pose * b;
    c = std::min(c, field_->at(p) - radius_);
    if (c < margin_ - 10.0) break;
  }
  return c;
}

}  // namespace bisnav
