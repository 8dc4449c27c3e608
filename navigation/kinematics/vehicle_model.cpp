#include "navigation/kinematics/vehicle_model.hpp"

#include <algorithm>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "navigation/core/angle.hpp"

namespace bisnav {
namespace {

using LD = long double;

// Below this |phi| the direct formulas lose precision to cancellation (x_C' is a difference of
// O(1/phi) terms); the series of tech-notes §2.3(c) for slope k = f'(0) is used instead. Its
// truncation error there is O(phi^6) relative, far below 1e-12.
constexpr double kSeriesPhi = 1e-5;

std::string num(double v) { return std::to_string(v); }

}  // namespace

VehicleModel::VehicleModel(VehicleParams p) : params_(std::move(p)) {}

Result<std::shared_ptr<const VehicleModel>> VehicleModel::create(const VehicleParams& p) {
  auto bad = [](const std::string& key, const std::string& msg) {
    return makeError(ErrorCode::kInvalidArgument, "vehicle." + key + ": " + msg);
  };
  if (!(p.wheelbase >= 0.1 && p.wheelbase <= 10.0)) return bad("wheelbase", "= " + num(p.wheelbase) + " is out of range [0.1, 10] m");
  const auto& lim = p.limits;
  if (!(lim.phi_max > 0.0 && lim.phi_max <= 1.2)) return bad("limits.phi_max", "= " + num(lim.phi_max) + " is out of range (0, 1.2] rad");
  if (!(lim.phi_rate_max > 0.0 && lim.phi_rate_max <= 10.0)) return bad("limits.phi_rate_max", "= " + num(lim.phi_rate_max) + " is out of range (0, 10] rad/s");
  if (!(lim.v_max > 0.0 && lim.v_max <= 30.0)) return bad("limits.v_max", "= " + num(lim.v_max) + " is out of range (0, 30] m/s");
  if (!(lim.v_reverse_max >= 0.0 && lim.v_reverse_max <= 30.0)) return bad("limits.v_reverse_max", "= " + num(lim.v_reverse_max) + " is out of range [0, 30] m/s");
  if (!(lim.a_max > 0.0 && lim.a_max <= 20.0)) return bad("limits.a_max", "= " + num(lim.a_max) + " is out of range (0, 20] m/s^2");
  if (!(lim.j_max > 0.0 && lim.j_max <= 100.0)) return bad("limits.j_max", "= " + num(lim.j_max) + " is out of range (0, 100] m/s^3");
  if (!(lim.a_lat_max > 0.0 && lim.a_lat_max <= 20.0)) return bad("limits.a_lat_max", "= " + num(lim.a_lat_max) + " is out of range (0, 20] m/s^2");
  if (p.footprint.size() < 3) return bad("footprint", "needs at least 3 vertices");
  const auto& c = p.coupling;
  if (c.kind == SteeringCoupling::Kind::kLinear) {
    if (!(c.k >= -1.0 && c.k < 1.0)) return bad("coupling.k", "= " + num(c.k) + " is out of range [-1, 1)");
  } else {
    if (c.table_phi.size() < 3 || c.table_phi.size() != c.table_phi_rear.size()) {
      return bad("coupling.table", "needs >= 3 (phi, phi_rear) pairs of equal length");
    }
    if (c.table_phi.front() != 0.0 || c.table_phi_rear.front() != 0.0) return bad("coupling.table", "must start at (0, 0)");
    for (std::size_t i = 1; i < c.table_phi.size(); ++i) {
      if (!(c.table_phi[i] > c.table_phi[i - 1])) return bad("coupling.table", "phi must be strictly increasing (row " + std::to_string(i) + ")");
      const double d0 = c.table_phi_rear[1] - c.table_phi_rear[0];
      const double di = c.table_phi_rear[i] - c.table_phi_rear[i - 1];
      if (d0 * di <= 0.0) return bad("coupling.table", "phi_rear must be strictly monotonic (row " + std::to_string(i) + ")");
    }
    if (c.table_phi.back() < lim.phi_max) return bad("coupling.table", "must cover phi_max = " + num(lim.phi_max));
  }
  auto model = std::shared_ptr<VehicleModel>(new VehicleModel(p));
  if (c.kind == SteeringCoupling::Kind::kTable) {
    // Natural cubic spline over the odd extension (knots -x_n .. x_n): C2, odd, smooth at 0.
    const std::size_t n = c.table_phi.size();
    std::vector<double> xs, ys;
    for (std::size_t i = n - 1; i > 0; --i) { xs.push_back(-c.table_phi[i]); ys.push_back(-c.table_phi_rear[i]); }
    for (std::size_t i = 0; i < n; ++i) { xs.push_back(c.table_phi[i]); ys.push_back(c.table_phi_rear[i]); }
    const std::size_t m = xs.size();
    std::vector<double> a(m, 0.0), b(m, 1.0), cc(m, 0.0), d(m, 0.0);
    for (std::size_t i = 1; i + 1 < m; ++i) {
      const double h0 = xs[i] - xs[i - 1], h1 = xs[i + 1] - xs[i];
      a[i] = h0 / 6.0; b[i] = (h0 + h1) / 3.0; cc[i] = h1 / 6.0;
      d[i] = (ys[i + 1] - ys[i]) / h1 - (ys[i] - ys[i - 1]) / h0;
    }
    for (std::size_t i = 1; i < m; ++i) {  // Thomas algorithm
      const double w = a[i] / b[i - 1];
      b[i] -= w * cc[i - 1];
      d[i] -= w * d[i - 1];
    }
    std::vector<double> mm(m, 0.0);
    mm[m - 1] = d[m - 1] / b[m - 1];
    for (std::size_t i = m - 1; i-- > 0;) mm[i] = (d[i] - cc[i] * mm[i + 1]) / b[i];
    model->spline_m_ = std::move(mm);
  }
  model->symmetric_ = c.kind == SteeringCoupling::Kind::kLinear && c.k == -1.0;
  model->standard_ = c.kind == SteeringCoupling::Kind::kLinear && c.k == 0.0;
  // The car must turn: phi - f(phi) > 0 and cos f > 0 on (0, phi_max].
  for (int i = 1; i <= 100; ++i) {
    const double phi = lim.phi_max * i / 100.0;
    const double f = model->rearSteer(phi);
    if (!(phi - f > 1e-9) || !(std::cos(f) > 0.05) || !(phi - f < kPi)) {
      return bad("coupling", "phi_rear = f(phi) must satisfy f(phi) < phi and |f| < 87 deg on (0, phi_max]; fails at phi = " + num(phi));
    }
  }
  model->buildTable();
  model->kappa_max_ = model->flat(lim.phi_max).kappa;
  return std::shared_ptr<const VehicleModel>(std::move(model));
}

double VehicleModel::rearSteer(double phi) const {
  const auto& c = params_.coupling;
  if (c.kind == SteeringCoupling::Kind::kLinear) return c.k * phi;
  const double sgn = phi < 0.0 ? -1.0 : 1.0, x = std::fabs(phi);
  const auto& xs = c.table_phi;
  const auto& ys = c.table_phi_rear;
  const std::size_t n = xs.size();
  if (x >= xs.back()) {  // linear extrapolation with the end slope
    const double h = xs[n - 1] - xs[n - 2];
    const std::size_t k = 2 * (n - 1);  // index of the last knot in spline_m_
    const double slope = (ys[n - 1] - ys[n - 2]) / h + h * (2.0 * spline_m_[k] + spline_m_[k - 1]) / 6.0;
    return sgn * (ys[n - 1] + slope * (x - xs[n - 1]));
  }
  std::size_t i = static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin()) - 1;
  const double h = xs[i + 1] - xs[i], t0 = xs[i + 1] - x, t1 = x - xs[i];
  const double m0 = spline_m_[n - 1 + i], m1 = spline_m_[n + i];
  const double y = (m0 * t0 * t0 * t0 + m1 * t1 * t1 * t1) / (6.0 * h) + (ys[i] / h - m0 * h / 6.0) * t0 +
                   (ys[i + 1] / h - m1 * h / 6.0) * t1;
  return sgn * y;
}

double VehicleModel::rearSteerDerivative(double phi) const {
  const auto& c = params_.coupling;
  if (c.kind == SteeringCoupling::Kind::kLinear) return c.k;
  const double x = std::fabs(phi);
  const auto& xs = c.table_phi;
  const auto& ys = c.table_phi_rear;
  const std::size_t n = xs.size();
  if (x >= xs.back()) {
    const double h = xs[n - 1] - xs[n - 2];
    const std::size_t k = 2 * (n - 1);
    return (ys[n - 1] - ys[n - 2]) / h + h * (2.0 * spline_m_[k] + spline_m_[k - 1]) / 6.0;
  }
  std::size_t i = static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin()) - 1;
  const double h = xs[i + 1] - xs[i], t0 = xs[i + 1] - x, t1 = x - xs[i];
  const double m0 = spline_m_[n - 1 + i], m1 = spline_m_[n + i];
  return (-m0 * t0 * t0 + m1 * t1 * t1) / (2.0 * h) + (ys[i + 1] - ys[i]) / h - (m1 - m0) * h / 6.0;
}

Vec2 VehicleModel::icr(double phi) const {
  const double L = params_.wheelbase, f = rearSteer(phi), s = std::sin(phi - f);
  return {-L * std::cos(phi) * std::sin(f) / s, L * std::cos(phi) * std::cos(f) / s};
}

double VehicleModel::icrAsymptoteX() const {
  const double k = rearSteerDerivative(0.0);
  return -params_.wheelbase * k / (1.0 - k);
}

namespace {

// ICR derivative terms at phi (long double), tech-notes §2.2-2.3. C = g (-sin f, cos f) with
// g = L cos(phi) / sin(phi - f).
struct IcrTerms {
  LD xc, yc, dxc, dyc, norm;
};

template <typename Model>
IcrTerms icrTerms(const Model& m, LD phi) {
  const LD L = m.wheelbase();
  const LD f = m.rearSteer(static_cast<double>(phi));
  const LD df = m.rearSteerDerivative(static_cast<double>(phi));
  const LD s = std::sin(phi - f), c = std::cos(phi - f);
  const LD g = L * std::cos(phi) / s;
  const LD dg = L * (-std::sin(phi) * s - std::cos(phi) * c * (1.0L - df)) / (s * s);
  const LD sf = std::sin(f), cf = std::cos(f);
  IcrTerms t;
  t.xc = -g * sf;
  t.yc = g * cf;
  t.dxc = -dg * sf - g * df * cf;
  t.dyc = dg * cf - g * df * sf;
  t.norm = std::hypot(t.dxc, t.dyc);
  return t;
}

// Integrand of lambda(phi) = y_C - \int_0^phi (|C'| + y_C') du, written as x_C'^2 / (|C'| - y_C')
// to avoid cancellation (tech-notes §2.3).
template <typename Model>
LD involuteIntegrand(const Model& m, LD u) {
  if (u <= 0.0L) return 0.0L;
  const IcrTerms t = icrTerms(m, u);
  return t.dxc * t.dxc / (t.norm - t.dyc);
}

// Flat geometry at x > 0 given the involute integral I(x). H = C + lambda T with T = C'/|C'|;
// H_y = y_C + lambda T_y is evaluated as I + lambda (1 + T_y) (no cancellation).
template <typename Model>
FlatGeometry geometryFromIntegral(const Model& m, double x, LD I) {
  const LD L = m.wheelbase();
  const IcrTerms t = icrTerms(m, static_cast<LD>(x));
  const LD lambda = t.yc - I;
  FlatGeometry g;
  g.P = static_cast<double>(t.xc + lambda * t.dxc / t.norm - L);
  g.Q = static_cast<double>(I + lambda * t.dxc * t.dxc / (t.norm * (t.norm - t.dyc)));
  g.gamma = static_cast<double>(std::atan2(t.dxc, -t.dyc));
  g.kappa = static_cast<double>(1.0L / lambda);
  g.dkappa = static_cast<double>(t.norm / (lambda * lambda));  // kappa' = |C'| kappa^2
  // gamma' by a central difference of the direct gamma (smooth; error ~1e-11, only a speed term).
  const LD h = 1e-5L;
  const IcrTerms tp = icrTerms(m, x + h), tm = icrTerms(m, x - h);
  g.dgamma = static_cast<double>((std::atan2(tp.dxc, -tp.dyc) - std::atan2(tm.dxc, -tm.dyc)) / (2 * h));
  return g;
}

}  // namespace

// Direct evaluation for phi >= 0 (odd/even extension applied by the callers).
FlatGeometry VehicleModel::flatExact(double phi) const {
  const double sgn = phi < 0.0 ? -1.0 : 1.0;
  const double x = std::fabs(phi);
  const double L = params_.wheelbase;
  FlatGeometry g;
  if (symmetric_ || standard_) {
    const double len = symmetric_ ? 0.5 * L : L;  // H = M (mid-point) or H = R
    g.P = -len;
    g.kappa = std::tan(x) / len;
    g.dkappa = 1.0 / (len * std::cos(x) * std::cos(x));
  } else if (x < kSeriesPhi) {
    const double k = rearSteerDerivative(0.0), x2 = x * x;
    g.P = -L / (1 - k) + L * k * (k + 1) / (1 - k) * x2;
    g.Q = 4 * L * k * k * (k + 1) * (k + 1) / (15 * (1 - k)) * x2 * x2 * x;
    g.gamma = 2 * k * (k + 1) / 3 * x2 * x;
    g.kappa = (1 - k) / L * (x + (k * k + k + 1) / 3 * x2 * x);
    g.dkappa = (1 - k) / L * (1 + (k * k + k + 1) * x2);
    g.dgamma = 2 * k * (k + 1) * x2;
  } else {
    const LD I = boost::math::quadrature::gauss_kronrod<LD, 31>::integrate(
        [this](LD u) { return involuteIntegrand(*this, u); }, 0.0L, static_cast<LD>(x), 10, 1e-12L);
    g = geometryFromIntegral(*this, x, I);
  }
  g.Q *= sgn;
  g.gamma *= sgn;
  g.kappa *= sgn;
  return g;
}

void VehicleModel::buildTable() {
  if (symmetric_ || standard_) return;  // closed form
  const double phi_end = params_.limits.phi_max + 4 * table_step_;
  const auto n = static_cast<std::size_t>(std::ceil(phi_end / table_step_)) + 1;
  table_.resize(n);
  // Cumulative integral of the involute term node to node (the same integrand as flatExact).
  LD I = 0.0L;
  for (std::size_t i = 0; i < n; ++i) {
    const LD x = static_cast<LD>(i) * table_step_;
    FlatGeometry g;
    if (static_cast<double>(x) < kSeriesPhi) {
      g = flatExact(static_cast<double>(x));
    } else {
      I += boost::math::quadrature::gauss_kronrod<LD, 31>::integrate(
          [this](LD u) { return involuteIntegrand(*this, u); }, x - table_step_, x, 2, 1e-12L);
      g = geometryFromIntegral(*this, static_cast<double>(x), I);
    }
    table_[i] = {g.P, g.Q, g.gamma, g.kappa, g.dkappa, g.dgamma};
  }
}

// 4-point cubic Lagrange interpolation on the uniform table; node -1 from the parities
// (P even; Q, gamma, kappa odd; dkappa even; dgamma even).
FlatGeometry VehicleModel::interpolate(double x) const {
  const double u = x / table_step_;
  auto i = static_cast<std::ptrdiff_t>(u);
  const auto last = static_cast<std::ptrdiff_t>(table_.size()) - 3;
  if (i > last) i = last;
  const double t = u - static_cast<double>(i);
  const double w0 = -t * (t - 1) * (t - 2) / 6.0, w1 = (t + 1) * (t - 1) * (t - 2) / 2.0;
  const double w2 = -(t + 1) * t * (t - 2) / 2.0, w3 = (t + 1) * t * (t - 1) / 6.0;
  std::array<double, 6> r{};
  constexpr std::array<double, 6> parity{1, -1, -1, -1, 1, 1};
  for (int q = 0; q < 6; ++q) {
    const double vm = i == 0 ? parity[q] * table_[1][q] : table_[i - 1][q];
    r[q] = w0 * vm + w1 * table_[i][q] + w2 * table_[i + 1][q] + w3 * table_[i + 2][q];
  }
  return {r[0], r[1], r[2], r[3], r[4], r[5]};
}

FlatGeometry VehicleModel::flat(double phi) const {
  if (symmetric_ || standard_) return flatExact(phi);
  const double sgn = phi < 0.0 ? -1.0 : 1.0;
  FlatGeometry g = interpolate(std::fabs(phi));
  g.Q *= sgn;
  g.gamma *= sgn;
  g.kappa *= sgn;
  return g;
}

Vec2 VehicleModel::flatPointBody(double phi) const {
  const FlatGeometry g = flat(phi);
  return {params_.wheelbase + g.P, g.Q};
}

double VehicleModel::phiFromKappa(double kappa) const {
  const double phi_max = params_.limits.phi_max;
  if (kappa >= kappa_max_) return phi_max;
  if (kappa <= -kappa_max_) return -phi_max;
  const double L = params_.wheelbase;
  if (symmetric_) return std::atan(0.5 * kappa * L);
  if (standard_) return std::atan(kappa * L);
  const double sgn = kappa < 0.0 ? -1.0 : 1.0, target = std::fabs(kappa);
  // Bracket on the table nodes (kappa increasing), then Newton with the interpolated slope.
  std::size_t lo = 0, hi = table_.size() - 1;
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (table_[mid][3] <= target ? lo : hi) = mid;
  }
  const double k0 = table_[lo][3], k1 = table_[hi][3];
  double x = (static_cast<double>(lo) + (target - k0) / (k1 - k0)) * table_step_;
  for (int it = 0; it < 4; ++it) {
    const FlatGeometry g = interpolate(x);
    const double dx = (g.kappa - target) / g.dkappa;
    x -= dx;
    if (std::fabs(dx) < 1e-15) break;
  }
  return sgn * std::clamp(x, 0.0, phi_max);
}

VehicleState VehicleModel::step(const VehicleState& s0, double v, double phi_dot, double dt) const {
  const double L = params_.wheelbase, phi_max = params_.limits.phi_max;
  VehicleState s = s0;
  s.v = v;
  s.phi = std::clamp(s.phi, -phi_max, phi_max);
  if (!(dt > 0.0)) return s;
  // R reference point (tech-notes §2.2): x_R' = v_R cos(theta + f), theta' = v sin(phi - f) / (L cos f),
  // v_R = v cos(phi) / cos(f).
  struct SteerTerms {
    double f, vr, omega;
  };
  auto steerTerms = [&](double phi) {
    if (symmetric_) return SteerTerms{-phi, v, 2.0 * v * std::sin(phi) / L};  // f = -phi: v_R = v
    if (standard_) return SteerTerms{0.0, v * std::cos(phi), v * std::sin(phi) / L};
    const double f = rearSteer(phi), cf = std::cos(f);
    return SteerTerms{f, v * std::cos(phi) / cf, v * std::sin(phi - f) / (L * cf)};
  };
  auto derivFrom = [](const SteerTerms& t, double theta, double& dx, double& dy, double& dth) {
    dx = t.vr * std::cos(theta + t.f);
    dy = t.vr * std::sin(theta + t.f);
    dth = t.omega;
  };
  auto deriv = [&](double theta, double phi, double& dx, double& dy, double& dth) {
    derivFrom(steerTerms(phi), theta, dx, dy, dth);
  };
  double remaining = dt;
  while (remaining > 0.0) {
    const bool at_limit = (phi_dot > 0.0 && s.phi >= phi_max) || (phi_dot < 0.0 && s.phi <= -phi_max);
    if (phi_dot == 0.0 || at_limit) {
      // Constant steering for the rest: exact arc about the ICR.
      double dx, dy, dth;
      deriv(s.theta, s.phi, dx, dy, dth);
      const double dtheta = dth * remaining;
      if (std::fabs(dtheta) < 1e-12) {
        s.x += dx * remaining;
        s.y += dy * remaining;
      } else {
        const Vec2 c = s.pose() * icr(s.phi);
        const double cs = std::cos(dtheta), sn = std::sin(dtheta);
        const double rx = s.x - c.x(), ry = s.y - c.y();
        s.x = c.x() + cs * rx - sn * ry;
        s.y = c.y() + sn * rx + cs * ry;
      }
      s.theta = wrapAngle(s.theta + dtheta);
      break;
    }
    // Steering: RK4 sub-steps of <= 0.01 rad of phi, up to the steering limit.
    const double to_limit = phi_dot > 0.0 ? (phi_max - s.phi) / phi_dot : (-phi_max - s.phi) / phi_dot;
    const double h = std::min(remaining, to_limit);
    const int n = std::max(1, static_cast<int>(std::ceil(std::fabs(phi_dot) * h / 0.01)));
    const double hs = h / n;
    const double phi_start = s.phi;
    // The steering terms depend on phi only; RK4 needs them at p0, pm, p1 (shared by k2 and k3).
    SteerTerms t0 = steerTerms(phi_start);
    for (int k = 0; k < n; ++k) {
      const double p0 = phi_start + k * hs * phi_dot;
      const SteerTerms tm = steerTerms(p0 + 0.5 * hs * phi_dot), t1 = steerTerms(p0 + hs * phi_dot);
      double k1x, k1y, k1t, k2x, k2y, k2t, k3x, k3y, k3t, k4x, k4y, k4t;
      derivFrom(t0, s.theta, k1x, k1y, k1t);
      derivFrom(tm, s.theta + 0.5 * hs * k1t, k2x, k2y, k2t);
      derivFrom(tm, s.theta + 0.5 * hs * k2t, k3x, k3y, k3t);
      derivFrom(t1, s.theta + hs * k3t, k4x, k4y, k4t);
      s.x += hs / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
      s.y += hs / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
      s.theta = wrapAngle(s.theta + hs / 6.0 * (k1t + 2 * k2t + 2 * k3t + k4t));
      t0 = t1;
    }
    s.phi = h < remaining ? (phi_dot > 0.0 ? phi_max : -phi_max) : phi_start + h * phi_dot;
    remaining -= h;
  }
  return s;
}

Vec2 VehicleModel::flatPoint(const VehicleState& s) const { return s.pose() * flatPointBody(s.phi); }

FlatConfig VehicleModel::toFlat(const VehicleState& s) const {
  const FlatGeometry g = flat(s.phi);
  const Vec2 h = s.pose() * Vec2(params_.wheelbase + g.P, g.Q);
  return {h.x(), h.y(), wrapAngle(s.theta + g.gamma), g.kappa};
}

VehicleState VehicleModel::fromFlat(const FlatConfig& q) const {
  VehicleState s;
  s.phi = phiFromKappa(q.kappa);
  const FlatGeometry g = flat(s.phi);
  s.theta = wrapAngle(q.tau - g.gamma);
  const double c = std::cos(s.theta), sn = std::sin(s.theta);
  const double bx = params_.wheelbase + g.P, by = g.Q;  // H in the body frame
  s.x = q.x - (c * bx - sn * by);
  s.y = q.y - (sn * bx + c * by);
  return s;
}

double VehicleModel::frontSpeedFromFlat(double v_flat, double phi, double phi_dot) const {
  if (symmetric_) return v_flat / std::cos(phi);
  if (std::fabs(phi) < kSeriesPhi) return v_flat;
  const FlatGeometry g = flat(phi);
  const double f = rearSteer(phi);
  return (v_flat * g.kappa - g.dgamma * phi_dot) * params_.wheelbase * std::cos(f) / std::sin(phi - f);
}

double VehicleModel::flatSpeedFromFront(double v_front, double phi, double phi_dot) const {
  if (symmetric_) return v_front * std::cos(phi);
  if (std::fabs(phi) < kSeriesPhi) return v_front;
  const FlatGeometry g = flat(phi);
  const double f = rearSteer(phi);
  const double omega = v_front * std::sin(phi - f) / (params_.wheelbase * std::cos(f));
  return (omega + g.dgamma * phi_dot) / g.kappa;
}

FlatRecovery VehicleModel::fromFlatDerivatives(const Vec2& y, const Vec2& dy, const Vec2& ddy, const Vec2& dddy,
                                               int direction) const {
  const double sd = direction < 0 ? -1.0 : 1.0;
  const double sp = dy.norm();
  FlatRecovery r;
  r.v_flat = sd * sp;
  const double psi = std::atan2(dy.y(), dy.x()) + (sd < 0 ? kPi : 0.0);
  double kappa = 0.0, dkappa = 0.0, accel = 0.0;
  if (sp > 1e-9) {
    const double cross = dy.x() * ddy.y() - dy.y() * ddy.x();
    const double dot = dy.dot(ddy);
    const double cross3 = dy.x() * dddy.y() - dy.y() * dddy.x();
    kappa = sd * cross / (sp * sp * sp);
    dkappa = sd * (cross3 / (sp * sp * sp) - 3.0 * cross * dot / std::pow(sp, 5));
    accel = sd * dot / sp;
  }
  r.kappa = kappa;
  r.dkappa_dt = dkappa;
  r.accel = accel;
  const FlatConfig q{y.x(), y.y(), wrapAngle(psi), kappa};
  r.state = fromFlat(q);
  const FlatGeometry g = flat(r.state.phi);
  r.phi_dot = dkappa / g.dkappa;
  r.state.v = frontSpeedFromFlat(r.v_flat, r.state.phi, r.phi_dot);
  return r;
}

std::vector<Vec2> VehicleModel::footprintAt(const Pose2& map_from_vehicle) const {
  std::vector<Vec2> out;
  out.reserve(params_.footprint.size());
  for (const auto& p : params_.footprint) out.push_back(map_from_vehicle * p);
  return out;
}

}  // namespace bisnav
