// Time parameterisation, technical-notes §6.3 (forward-backward pass + C3 smoothing) and §2.5
// (flat output derivatives along s(t)).
#include "navigation/planning/speed_profile.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace bisnav {
namespace {

struct Segment {
  std::size_t b = 0, e = 0;  // inclusive indices into the path
  int dir = 1;
  // fine time law, t_k = k * h from the segment start
  std::vector<double> s, v, a, j;
  double duration = 0.0;
};

// Centred moving average with m (odd) samples and zero padding outside.
std::vector<double> boxFilter(const std::vector<double>& x, int m) {
  const int n = static_cast<int>(x.size()), h = m / 2;
  std::vector<double> prefix(static_cast<std::size_t>(n) + 1, 0.0), y(x.size(), 0.0);
  for (int i = 0; i < n; ++i) prefix[static_cast<std::size_t>(i) + 1] = prefix[static_cast<std::size_t>(i)] + x[static_cast<std::size_t>(i)];
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - h), hi = std::min(n - 1, i + h);
    y[static_cast<std::size_t>(i)] = (prefix[static_cast<std::size_t>(hi) + 1] - prefix[static_cast<std::size_t>(lo)]) / m;
  }
  return y;
}

double speedRatio(const VehicleModel& model, double phi) {  // |v_H| per |v_F| at phi_dot = 0
  const double vf = std::abs(model.frontSpeedFromFlat(1.0, phi, 0.0));
  return vf > 1e-9 ? 1.0 / vf : 1.0;
}

// Index i with s_i <= s < s_{i+1} inside [b, e].
std::size_t locate(const std::vector<FlatPoint>& p, std::size_t b, std::size_t e, double s) {
  auto it = std::upper_bound(p.begin() + static_cast<std::ptrdiff_t>(b), p.begin() + static_cast<std::ptrdiff_t>(e) + 1, s,
                             [](double v, const FlatPoint& f) { return v < f.s; });
  std::size_t i = static_cast<std::size_t>(it - p.begin());
  if (i > b) --i;
  return std::min(i, e > b ? e - 1 : b);
}

FlatPoint interpolatePoint(const std::vector<FlatPoint>& p, std::size_t b, std::size_t e, double s) {
  if (e == b) return p[b];
  const std::size_t i = locate(p, b, e, s);
  const FlatPoint &A = p[i], &B = p[i + 1];
  const double ds = B.s - A.s, u = ds > 1e-12 ? std::clamp((s - A.s) / ds, 0.0, 1.0) : 0.0;
  FlatPoint f = A;
  f.p = A.p + u * (B.p - A.p);
  f.tau = wrapAngle(A.tau + u * angleDiff(B.tau, A.tau));
  f.kappa = A.kappa + u * (B.kappa - A.kappa);
  f.dkappa_ds = A.dkappa_ds + u * (B.dkappa_ds - A.dkappa_ds);
  f.s = s;
  return f;
}

}  // namespace

SpeedLimits speedLimitsFrom(const VehicleLimits& l) {
  return {l.v_max, l.v_reverse_max, l.a_max, l.j_max, l.a_lat_max, l.phi_rate_max};
}

Result<Trajectory> timeParameterise(const std::vector<FlatPoint>& path, const VehicleModel& model,
                                    const SpeedLimits& lim, double dt, double v_start) {
  if (path.size() < 2) return makeError(ErrorCode::kInvalidArgument, "time parameterisation needs >= 2 path points");
  if (!(dt > 0.0) || !(lim.v_max > 0) || !(lim.v_reverse_max > 0) || !(lim.a_max > 0) || !(lim.j_max > 0) ||
      !(lim.a_lat_max > 0) || !(lim.phi_rate_max > 0))
    return makeError(ErrorCode::kInvalidArgument, "speed limits and dt must be > 0");
  for (std::size_t i = 1; i < path.size(); ++i)
    if (!(path[i].s >= path[i - 1].s)) return makeError(ErrorCode::kInvalidArgument, "path arc length not monotonic");

  // Same-direction segments.
  std::vector<Segment> segs;
  {
    // A cusp is a change of dir; the planner duplicates the junction point (same s) at a cusp.
    std::size_t b = 0;
    for (std::size_t i = 1; i <= path.size(); ++i) {
      if (i < path.size() && path[i].dir == path[b].dir) continue;
      Segment sg;
      sg.b = b;
      sg.e = i - 1;
      sg.dir = path[b].dir;
      if (sg.e > sg.b && path[sg.e].s - path[sg.b].s > 1e-9) segs.push_back(sg);
      b = i;
    }
  }
  if (segs.empty()) return makeError(ErrorCode::kInvalidArgument, "path has zero length");
  const double h = std::min(0.005, dt / 4.0);
  const double w = 2.2 * lim.a_max / lim.j_max;  // box width (s): |jerk| <= 2 a / w < j_max
  const int m = std::max(1, static_cast<int>(std::ceil(w / h))) | 1;

  // Lower bounds over the steering range (sampled finely, 1e-3 relative slack) of |v_H| / |v_F|
  // and of dkappa/dphi: a sample below both needs no steering kinematics in the checks.
  double ratio_floor = 1e300, dk_floor = 1e300;
  {
    const double pm = model.params().limits.phi_max;
    for (int i = 0; i <= 256; ++i) {
      const double phi = -pm + 2.0 * pm * i / 256;
      ratio_floor = std::min(ratio_floor, speedRatio(model, phi));
      dk_floor = std::min(dk_floor, model.flat(phi).dkappa);
    }
    ratio_floor *= 1.0 - 1e-3;
    dk_floor *= 1.0 - 1e-3;
  }
  for (Segment& sg : segs) {
    const std::size_t n = sg.e - sg.b + 1;
    // A moving start (a replan while driving): the first segment starts at |v_start| (as v_H) when it
    // goes the car's way; it holds that speed for the raw time w, so that after the two box filters
    // (support +-w) the profile starts at exactly v0 with a = j = 0 (continuous with the car's motion).
    double v0 = 0.0;
    if (&sg == &segs.front() && std::isfinite(v_start) && v_start * sg.dir > 0.0)
      v0 = std::abs(v_start) * speedRatio(model, model.phiFromKappa(path[sg.b].kappa));
    std::vector<double> vlim(n), phis(n);
    for (std::size_t k = 0; k < n; ++k) {
      const FlatPoint& f = path[sg.b + k];
      const double phi = model.phiFromKappa(f.kappa);
      phis[k] = phi;
      double v = (sg.dir > 0 ? lim.v_max : lim.v_reverse_max) * speedRatio(model, phi);
      if (std::abs(f.kappa) > 1e-9) v = std::min(v, std::sqrt(lim.a_lat_max / std::abs(f.kappa)));
      const double dk = model.flat(phi).dkappa;
      if (std::abs(f.dkappa_ds) > 1e-9) v = std::min(v, lim.phi_rate_max * dk / std::abs(f.dkappa_ds));
      vlim[k] = std::max(v, 0.02);
    }
    const double S = path[sg.e].s - path[sg.b].s;
    bool ok = false;
    double scale = 0.97;
    // A moving start that cannot be met within the limits at this scale (e.g. a leg too short, or too
    // curved, to keep v0 for w) is parameterised again from rest at the same scale before the scale is
    // lowered: a replan never fails, nor crawls, because the car was moving (exec_blocked_lane seed 1:
    // scaling the whole leg down for the start's sake gave a 0.2 m/s plan).
    double v0_try = v0;
    for (int attempt = 0; attempt < 24 && !ok; ++attempt) {
      {
        // Forward-backward pass on v(s), v = 0 at both ends; a moving start holds vs over hold_m = vs w
        // (raw time w), the hold's end inserted exactly (it may fall between two path samples).
        std::vector<double> v(n);
        const double a_eff = 0.95 * lim.a_max;
        const double vs = std::min(v0_try, scale * vlim[0]), hold_m = vs * w;
        auto sAt = [&](std::size_t k) { return path[sg.b + k].s - path[sg.b].s; };
        v[0] = vs;
        for (std::size_t k = 1; k < n; ++k) {
          const double s0 = sAt(k - 1), s1 = sAt(k);
          if (s1 <= hold_m) {
            v[k] = std::min(scale * vlim[k], v[k - 1]);
          } else {
            v[k] = std::min(scale * vlim[k], std::sqrt(v[k - 1] * v[k - 1] + 2.0 * a_eff * (s1 - std::max(s0, hold_m))));
          }
        }
        v[n - 1] = 0.0;
        for (std::size_t k = n - 1; k-- > 0;) {
          const double ds = path[sg.b + k + 1].s - path[sg.b + k].s;
          v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2.0 * a_eff * ds));
        }
        // Raw time law t(s); t_hold: the end of the hold, inside the interval [k_hold - 1, k_hold].
        std::vector<double> t(n, 0.0);
        std::size_t k_hold = 0;
        double t_hold = 0.0;
        for (std::size_t k = 1; k < n; ++k) {
          const double s0 = sAt(k - 1), s1 = sAt(k), ds = s1 - s0;
          if (vs > 0.0 && s0 < hold_m && s1 > hold_m) {
            t_hold = t[k - 1] + (hold_m - s0) / std::max(v[k - 1], 1e-6);
            k_hold = k;
            t[k] = t_hold + 2.0 * (s1 - hold_m) / std::max(v[k] + v[k - 1], 1e-6);
          } else {
            t[k] = t[k - 1] + (ds > 0 ? 2.0 * ds / std::max(v[k] + v[k - 1], 1e-6) : 0.0);
          }
        }
        // Fine grid with zero padding of m samples each side (a moving start: v[0] before the start, and
        // the samples before it are dropped after the filter), speed sampled from v(t).
        const int pad = m;
        const int nt = static_cast<int>(std::ceil(t[n - 1] / h)) + 1 + 2 * pad;
        std::vector<double> vr(static_cast<std::size_t>(nt), 0.0);
        std::size_t idx = 0;
        for (int k = 0; k < nt; ++k) {
          const double tk = (k - pad) * h;
          if (tk <= 0.0) {
            vr[static_cast<std::size_t>(k)] = v[0];
            continue;
          }
          if (tk >= t[n - 1]) continue;
          while (idx + 1 < n && t[idx + 1] < tk) ++idx;
          double t_lo = t[idx];
          if (k_hold > 0 && idx + 1 == k_hold) {
            if (tk <= t_hold) {
              vr[static_cast<std::size_t>(k)] = v[idx];
              continue;
            }
            t_lo = t_hold;
          }
          const double dtk = t[idx + 1] - t_lo;
          const double u = dtk > 0 ? (tk - t_lo) / dtk : 0.0;
          vr[static_cast<std::size_t>(k)] = v[idx] + u * (v[idx + 1] - v[idx]);
        }
        std::vector<double> v2 = boxFilter(boxFilter(vr, m), m);
        if (v[0] > 0.0) v2.erase(v2.begin(), v2.begin() + pad);
        // Distance: trapezoid, rescaled to end exactly at S.
        std::vector<double> s(v2.size(), 0.0);
        for (std::size_t k = 1; k < v2.size(); ++k) s[k] = s[k - 1] + 0.5 * h * (v2[k] + v2[k - 1]);
        const double sc = s.back() > 1e-12 ? S / s.back() : 1.0;
        for (std::size_t k = 0; k < v2.size(); ++k) { s[k] *= sc; v2[k] *= sc; }
        std::vector<double> a(v2.size(), 0.0), j(v2.size(), 0.0);
        for (std::size_t k = 1; k + 1 < v2.size(); ++k) a[k] = (v2[k + 1] - v2[k - 1]) / (2 * h);
        if (v[0] > 0.0 && v2.size() > 1) a[0] = (v2[1] - v2[0]) / h;  // a moving start: its own slope, not 0
        for (std::size_t k = 1; k + 1 < a.size(); ++k) j[k] = (a[k + 1] - a[k - 1]) / (2 * h);
        // Check every fine step against every limit.
        // (kappa and dkappa/ds interpolated as interpolatePoint does, with a cursor since s[k] grows;
        // the steering kinematics only where the cheap bounds over the steering range do not
        // already clear the sample.)
        ok = true;
        const double v_dir = sg.dir > 0 ? lim.v_max : lim.v_reverse_max;
        std::size_t cur = sg.b;
        for (std::size_t k = 0; k < v2.size() && ok; ++k) {
          if (std::abs(a[k]) > lim.a_max || std::abs(j[k]) > lim.j_max) ok = false;
          const double sk = path[sg.b].s + s[k];
          while (cur + 1 < sg.e && path[cur + 1].s <= sk) ++cur;
          double kap = path[cur].kappa, dkds = path[cur].dkappa_ds;
          if (sg.e > sg.b) {
            const FlatPoint &A = path[cur], &B = path[cur + 1];
            const double ds = B.s - A.s, u = ds > 1e-12 ? std::clamp((sk - A.s) / ds, 0.0, 1.0) : 0.0;
            kap = A.kappa + u * (B.kappa - A.kappa);
            dkds = A.dkappa_ds + u * (B.dkappa_ds - A.dkappa_ds);
          }
          if (v2[k] * v2[k] * std::abs(kap) > lim.a_lat_max) ok = false;
          if (v2[k] <= v_dir * ratio_floor && v2[k] * std::abs(dkds) <= lim.phi_rate_max * dk_floor) continue;
          const double phi = model.phiFromKappa(kap);
          if (v2[k] > v_dir * speedRatio(model, phi)) ok = false;
          if (v2[k] * std::abs(dkds) > lim.phi_rate_max * model.flat(phi).dkappa) ok = false;
        }
        sg.s = std::move(s);
        sg.v = std::move(v2);
        sg.a = std::move(a);
        sg.j = std::move(j);
        sg.duration = h * static_cast<double>(sg.v.size() - 1);
      }
      if (ok) break;
      if (v0_try > 0.0) {
        v0_try = 0.0;  // the same scale from rest
      } else {
        scale *= 0.8;
        v0_try = v0;
        if (scale < 0.97 * std::pow(0.8, 11.5)) break;  // 12 scales, as before
      }
    }
    if (!ok) return makeError(ErrorCode::kInternal, "speed profile: limits not met after scaling down",
                              "segment " + std::to_string(sg.b) + ".." + std::to_string(sg.e));
  }

  Trajectory traj;
  traj.dt = dt;
  traj.length = path.back().s - path.front().s;
  traj.cusps = segs.empty() ? 0 : static_cast<int>(segs.size()) - 1;
  double total = 0.0;
  for (const Segment& sg : segs) total += sg.duration;
  const int nsamples = static_cast<int>(std::floor(total / dt + 1e-9)) + 1;
  const bool add_last = total - (nsamples - 1) * dt > 1e-9;
  std::size_t si = 0;
  double t0 = 0.0;  // start time of segment si
  auto emit = [&](double t) {
    while (si + 1 < segs.size() && t > t0 + segs[si].duration) { t0 += segs[si].duration; ++si; }
    const Segment& sg = segs[si];
    const double x = std::clamp((t - t0) / h, 0.0, static_cast<double>(sg.v.size() - 1));
    const std::size_t k = std::min(static_cast<std::size_t>(x), sg.v.size() - 1);
    const std::size_t k1 = std::min(k + 1, sg.v.size() - 1);
    const double u = x - static_cast<double>(k);
    auto lerp = [&](const std::vector<double>& q) { return q[k] + u * (q[k1] - q[k]); };
    const double s = lerp(sg.s), sd = lerp(sg.v), sdd = lerp(sg.a), sddd = lerp(sg.j);
    const FlatPoint f = interpolatePoint(path, sg.b, sg.e, path[sg.b].s + s);
    const Vec2 T(std::cos(f.tau), std::sin(f.tau)), N(-T.y(), T.x());
    const double vh = sg.dir * sd, ah = sg.dir * sdd, jh = sg.dir * sddd, sigma = f.dkappa_ds * sd;
    TrajectorySample smp;
    smp.t = t;
    smp.s = f.s - path.front().s;
    smp.y = f.p;
    smp.dy = vh * T;
    smp.ddy = ah * T + vh * vh * f.kappa * N;
    smp.dddy = (jh - vh * vh * vh * f.kappa * f.kappa) * T + vh * (3.0 * ah * f.kappa + vh * sigma) * N;
    smp.tau = f.tau;
    smp.kappa = f.kappa;
    smp.state = model.fromFlat(f.config());
    const double phi = smp.state.phi;
    smp.phi_dot = sigma / model.flat(phi).dkappa;
    smp.state.v = model.frontSpeedFromFlat(vh, phi, smp.phi_dot);
    smp.direction = sg.dir;
    traj.samples.push_back(smp);
  };
  for (int i = 0; i < nsamples; ++i) emit(i * dt);
  if (add_last) emit(total);
  return traj;
}

}  // namespace bisnav
