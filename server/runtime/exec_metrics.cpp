// Execution metrics (see exec_metrics.hpp).
#include "server/runtime/exec_metrics.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "navigation/core/angle.hpp"

namespace bisnav {
namespace {

// Reference state at tau: linear interpolation between samples (angles through angleDiff).
VehicleState referenceAt(const Trajectory& tr, double tau) {
  const auto& s = tr.samples;
  if (tau <= s.front().t) return s.front().state;
  if (tau >= s.back().t) return s.back().state;
  auto k = static_cast<std::size_t>(std::floor(tau / tr.dt));
  k = std::min(k, s.size() - 2);
  while (k + 1 < s.size() - 1 && s[k + 1].t < tau) ++k;
  while (k > 0 && s[k].t > tau) --k;
  const double span = s[k + 1].t - s[k].t;
  const double a = span > 0.0 ? (tau - s[k].t) / span : 0.0;
  VehicleState r = s[k].state;
  const VehicleState& b = s[k + 1].state;
  r.x += a * (b.x - r.x);
  r.y += a * (b.y - r.y);
  r.theta = wrapAngle(r.theta + a * angleDiff(b.theta, r.theta));
  r.v += a * (b.v - r.v);
  return r;
}

nlohmann::json percentiles(std::vector<double> v) {
  if (v.empty()) return {{"p50", nullptr}, {"p99", nullptr}, {"max", nullptr}, {"n", 0}};
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<std::size_t>(std::floor(p * static_cast<double>(v.size() - 1) + 0.5)))]; };
  return {{"p50", q(0.5)}, {"p99", q(0.99)}, {"max", v.back()}, {"n", v.size()}};
}

}  // namespace

void ExecMetrics::add(double t, double dt, const VehicleState& truth, const TickTelemetry& tel, const Trajectory* traj,
                      double localiser_us) {
  t_end_ = t;
  if (tel.arrived && t_arrived_ < 0.0) t_arrived_ = t;
  tick_us_.push_back(tel.tick_us);
  tick_cpu_us_.push_back(tel.tick_cpu_us);
  loc_us_.push_back(localiser_us);
  const Vec2 p(truth.x, truth.y);
  {
    const double e = std::hypot(tel.pose.x - truth.x, tel.pose.y - truth.y);
    loc_ss_ += e * e;
    loc_max_ = std::max(loc_max_, e);
    ++loc_n_;
  }
  if (have_prev_ && t_arrived_ < 0.0) path_ += (p - prev_p_).norm();
  prev_p_ = p;
  // Acceleration and jerk of the true speed.
  if (have_prev_) {
    const double a = (truth.v - prev_v_) / dt;
    const bool up = a * truth.v > 0.0;
    (up ? a_up_ : a_brake_) = std::max(up ? a_up_ : a_brake_, std::fabs(a));
    if (slowed_) (up ? as_a_up_ : as_a_brake_) = std::max(up ? as_a_up_ : as_a_brake_, std::fabs(a));
    if (have_a_) {
      const double j = (a - prev_a_) / dt;
      (up ? j_up_ : j_brake_) = std::max(up ? j_up_ : j_brake_, std::fabs(j));
      if (slowed_) (up ? as_j_up_ : as_j_brake_) = std::max(up ? as_j_up_ : as_j_brake_, std::fabs(j));
      const bool burst = up && j * truth.v > 0.0;
      if (slowed_) (burst ? as_j_burst_ : as_j_other_) = std::max(burst ? as_j_burst_ : as_j_other_, std::fabs(j));
    }
    prev_a_ = a;
    have_a_ = true;
  }
  prev_v_ = truth.v;
  have_prev_ = true;
  const bool driving = tel.stop == StopReason::kNone && !tel.arrived;
  if (!driving) return;
  // Avoidance slow-downs (events: entering the slowed state).
  const bool slow = tel.desired.v > 0.1 && tel.avoided.v < 0.8 * tel.desired.v - 0.05;
  if (slow && !in_slowdown_) ++slowdowns_;
  in_slowdown_ = slow;
  slowed_ = slowed_ || slow;
  // Modes.
  ++drive_ticks_;
  ++mode_ticks_[static_cast<std::size_t>(tel.mode)];
  if (have_mode_ && tel.mode != last_mode_) ++switches_;
  last_mode_ = tel.mode;
  have_mode_ = true;
  // Tracking in flat mode.
  if (tel.mode == ControlMode::kFlat && traj && !traj->empty()) {
    const VehicleState r = referenceAt(*traj, tel.tau);
    const double dx = truth.x - r.x, dy = truth.y - r.y;
    const double lat = -std::sin(r.theta) * dx + std::cos(r.theta) * dy;
    const double he = angleDiff(truth.theta, r.theta);
    lat_ss_ += lat * lat;
    lat_max_ = std::max(lat_max_, std::fabs(lat));
    head_ss_ += he * he;
    ++track_n_;
  }
}

void ExecMetrics::write(nlohmann::json& m, std::uint64_t replans, bool reached) const {
  const double n = static_cast<double>(std::max<std::size_t>(drive_ticks_, 1));
  const double tn = static_cast<double>(std::max<std::size_t>(track_n_, 1));
  m["reached"] = reached;
  m["time_s"] = t_arrived_ >= 0.0 ? t_arrived_ : t_end_;
  m["path_length_m"] = path_;
  m["replans"] = replans;
  m["mode_fraction"] = {{"flat", static_cast<double>(mode_ticks_[0]) / n},
                        {"ttb", static_cast<double>(mode_ticks_[1]) / n},
                        {"frozen", static_cast<double>(mode_ticks_[2]) / n}};
  m["mode_switches"] = switches_;
  m["tracking"] = {{"lateral_rms_m", std::sqrt(lat_ss_ / tn)}, {"lateral_max_m", lat_max_},
                   {"heading_rms_deg", deg(std::sqrt(head_ss_ / tn))}, {"samples", track_n_}};
  m["max_abs_accel"] = std::max(a_up_, a_brake_);
  m["max_abs_jerk"] = std::max(j_up_, j_brake_);
  const CommandLimitTable lt = limitTableFrom(limits_);
  m["accel"] = {{"speedup_max", a_up_}, {"brake_max", a_brake_}, {"jerk_speedup_max", j_up_},
                {"jerk_brake_max", j_brake_}, {"limit_a_max", lt.a_max}, {"limit_a_brake_max", lt.a_brake_max},
                {"limit_j_max", lt.j_max}, {"limit_j_brake_max", lt.j_brake_max},
                {"within_limits", a_up_ <= lt.a_max * 1.05 && a_brake_ <= lt.a_brake_max * 1.05 &&
                                      j_up_ <= lt.j_max * 1.05 && j_brake_ <= lt.j_brake_max * 1.05}};
  m["after_slowdown"] = {{"slowdowns", slowdowns_}, {"speedup_max", as_a_up_}, {"brake_max", as_a_brake_},
                         {"jerk_speedup_max", as_j_up_}, {"jerk_brake_max", as_j_brake_},
                         {"within_limits", as_a_up_ <= lt.a_max * 1.05 && as_j_up_ <= lt.j_max * 1.05 &&
                                               as_a_brake_ <= lt.a_brake_max * 1.05 && as_j_brake_ <= lt.j_brake_max * 1.05},
                         {"jerk_burst_max", as_j_burst_}, {"jerk_other_max", as_j_other_},
                         {"within_limits_bursts", as_a_up_ <= lt.a_max * 1.05 && as_j_burst_ <= lt.j_max * 1.05 &&
                                                      as_a_brake_ <= lt.a_brake_max * 1.05 &&
                                                      as_j_other_ <= lt.j_brake_max * 1.05}};
  m["tick_us"] = percentiles(tick_us_);
  m["tick_cpu_us"] = percentiles(tick_cpu_us_);
  m["localiser_us"] = percentiles(loc_us_);
  m["localisation"] = {{"pos_err_max_m", loc_max_},
                       {"pos_err_rms_m", loc_n_ ? std::sqrt(loc_ss_ / static_cast<double>(loc_n_)) : 0.0}};
}

}  // namespace bisnav
