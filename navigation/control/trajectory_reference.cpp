#include "navigation/control/trajectory_reference.hpp"

#include <algorithm>
#include <cmath>

#include "navigation/core/angle.hpp"

namespace bisnav {

TrajectorySample sampleAt(const Trajectory& tr, double t) {
  if (tr.samples.empty()) return {};
  const auto& s = tr.samples;
  if (t <= s.front().t) return s.front();
  if (t >= s.back().t) return s.back();
  // Samples are uniform in time in practice; locate by dt, fix up by search.
  std::size_t i = 0;
  if (tr.dt > 0.0) i = static_cast<std::size_t>(std::clamp((t - s.front().t) / tr.dt, 0.0, static_cast<double>(s.size() - 1)));
  while (i + 1 < s.size() && s[i + 1].t <= t) ++i;
  while (i > 0 && s[i].t > t) --i;
  if (i + 1 >= s.size()) return s.back();
  const auto& a = s[i];
  const auto& b = s[i + 1];
  const double span = b.t - a.t;
  const double u = span > 0.0 ? (t - a.t) / span : 0.0;
  auto lerp = [u](double x, double y) { return x + u * (y - x); };
  TrajectorySample r = a;
  r.t = t;
  r.s = lerp(a.s, b.s);
  r.y = a.y + u * (b.y - a.y);
  r.dy = a.dy + u * (b.dy - a.dy);
  r.ddy = a.ddy + u * (b.ddy - a.ddy);
  r.dddy = a.dddy + u * (b.dddy - a.dddy);
  r.tau = a.tau + u * angleDiff(b.tau, a.tau);
  r.kappa = lerp(a.kappa, b.kappa);
  r.state.x = lerp(a.state.x, b.state.x);
  r.state.y = lerp(a.state.y, b.state.y);
  r.state.theta = wrapAngle(a.state.theta + u * angleDiff(b.state.theta, a.state.theta));
  r.state.phi = lerp(a.state.phi, b.state.phi);
  r.state.v = lerp(a.state.v, b.state.v);
  r.phi_dot = lerp(a.phi_dot, b.phi_dot);
  return r;
}

int nearestSample(const Trajectory& tr, const Vec2& p, double t_lo, double t_hi) {
  int best = -1;
  double bd = 1e300;
  for (std::size_t i = 0; i < tr.samples.size(); ++i) {
    const auto& s = tr.samples[i];
    if (s.t < t_lo || s.t > t_hi) continue;
    const double d = (s.y - p).squaredNorm();
    if (d < bd) {
      bd = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace bisnav
