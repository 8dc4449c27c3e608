// Two-step planner orchestration (tech-notes §6.1): validation, holonomic path, approximation by
// recursive subdivision with the steering method (+ stall repair), smoothing, speed profile.
#include "navigation/planning/planner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "navigation/planning/internal/local_planner.hpp"
#include "navigation/planning/internal/reachability.hpp"
#include "navigation/planning/internal/rs_search.hpp"
#include "navigation/planning/cc_path.hpp"
#include "navigation/planning/speed_profile.hpp"

namespace bisnav {

using planning_internal::LocalPlanner;

std::string_view planStatusName(PlanStatus s) {
  switch (s) {
    case PlanStatus::kExact: return "EXACT";
    case PlanStatus::kInvalidStart: return "INVALID_START";
    case PlanStatus::kInvalidGoal: return "INVALID_GOAL";
    case PlanStatus::kNoPath: return "NO_PATH";
    case PlanStatus::kTimeout: return "TIMEOUT";
    case PlanStatus::kCancelled: return "CANCELLED";
  }
  return "NO_PATH";
}

Planner::Planner(std::shared_ptr<const VehicleModel> model, std::shared_ptr<const DistanceField> field,
                 PlannerOptions options)
    : model_(std::move(model)), field_(std::move(field)), options_(options),
      checker_(model_, field_, options.safety_margin_m) {}

Planner::~Planner() = default;

namespace {

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

PlanResult Planner::plan(const PlanRequest& req) const {
  SteadyClock own_clock;
  const Clock& clock = req.clock ? *req.clock : static_cast<const Clock&>(own_clock);
  const double t0 = clock.now();
  const double budget = req.budget_s > 0 ? req.budget_s : options_.budget_s;
  const double deadline = t0 + budget;
  PlanResult res;
  auto finish = [&](PlanStatus st, std::string msg) {
    res.status = st;
    res.message = std::move(msg);
    res.time_ms = (clock.now() - t0) * 1e3;
    return res;
  };
  auto cancelled = [&] { return req.cancel && req.cancel->load(std::memory_order_relaxed); };

  // ---- Input validation -------------------------------------------------------------------
  if (!model_) return finish(PlanStatus::kNoPath, "no vehicle model");
  if (!field_ || field_->geometry.cells() == 0 || field_->dist.size() != field_->geometry.cells())
    return finish(PlanStatus::kInvalidStart, "the map is empty (0x0 cells): start is outside the map");
  if (!(model_->kappaMax() > 1e-6))
    return finish(PlanStatus::kNoPath, "the vehicle cannot steer (phi_max = 0): no curvature-bounded path");
  const VehicleState& st = req.start;
  if (!std::isfinite(st.x) || !std::isfinite(st.y) || !std::isfinite(st.theta) || !std::isfinite(st.phi))
    return finish(PlanStatus::kInvalidStart, "start pose is not finite (NaN or inf)");
  if (!std::isfinite(req.goal.x) || !std::isfinite(req.goal.y) || !std::isfinite(req.goal.theta))
    return finish(PlanStatus::kInvalidGoal, "goal pose is not finite (NaN or inf)");
  const GridGeometry& g = field_->geometry;
  const double gx1 = g.origin.x() + g.width * g.resolution, gy1 = g.origin.y() + g.height * g.resolution;
  if (!g.containsPoint(st.pose().translation()))
    return finish(PlanStatus::kInvalidStart, fmt("start (%.3f, %.3f) is outside the map", st.x, st.y) +
                                                 fmt(" [%.2f..%.2f] x", g.origin.x(), gx1) +
                                                 fmt(" [%.2f..%.2f]", g.origin.y(), gy1));
  if (!g.containsPoint(req.goal.translation()))
    return finish(PlanStatus::kInvalidGoal, fmt("goal (%.3f, %.3f) is outside the map", req.goal.x, req.goal.y) +
                                                fmt(" [%.2f..%.2f] x", g.origin.x(), gx1) +
                                                fmt(" [%.2f..%.2f]", g.origin.y(), gy1));
  VehicleState s0 = st;
  s0.phi = std::clamp(s0.phi, -model_->params().limits.phi_max, model_->params().limits.phi_max);
  const double c_start = checker_.clearance(s0.pose());
  if (c_start < options_.safety_margin_m) {
    res.min_clearance_m = c_start;
    return finish(PlanStatus::kInvalidStart, fmt("start in collision: footprint clearance %.3f m", c_start));
  }
  VehicleState gs{req.goal.x, req.goal.y, req.goal.theta, 0.0, 0.0};
  const double c_goal = checker_.clearance(gs.pose());
  if (c_goal < options_.safety_margin_m) {
    res.min_clearance_m = c_goal;
    return finish(PlanStatus::kInvalidGoal, fmt("goal in collision: footprint clearance %.3f m", c_goal));
  }
  const FlatConfig qs = model_->toFlat(s0), qg = model_->toFlat(gs);

  LocalPlanner lp(*model_, checker_, options_);
  // Necessary condition: a corridor for the disc the footprint contains around H.
  {
    const Vec2 h = model_->flatPointBody(0.0);
    double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
    for (const Vec2& p : model_->params().footprint) {
      xmin = std::min(xmin, p.x()); xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y());
    }
    const double r_in = std::min({h.x() - xmin, xmax - h.x(), h.y() - ymin, ymax - h.y()}) - 1.5 * g.resolution;
    if (r_in > 0 && !planning_internal::sameFreeComponent(*field_, Vec2(qs.x, qs.y), Vec2(qg.x, qg.y), r_in))
      return finish(PlanStatus::kNoPath,
                    fmt("goal unreachable: no free corridor of width %.2f m joins start and goal", 2 * r_in));
  }

  // ---- Step 1 + 2 + 3: RS topology, shortcuts, continuous-curvature realisation ---------------
  // Stages are budgeted by iteration counts (deterministic for a seed); the overall budget and the
  // cancel flag are a hard stop only (-> TIMEOUT / CANCELLED, never a different path).
  std::mt19937_64 rng(req.seed * 0x9E3779B97F4A7C15ULL + 0x1234567ULL);
  auto hardStop = [&] { return cancelled() || clock.now() > deadline; };
  const double kmax = lp.kappaMax();
  const double rho = std::max(1.0, options_.rs_radius_factor) / kmax;
  CcOptions cco;
  cco.kappa_max = kmax;
  cco.sigma_max = lp.dkappaMax();
  cco.word_kappa = 1.0 / rho;
  cco.step = std::clamp(options_.cc_step_m, 0.002, 0.05);
  const std::size_t check_every = std::max<std::size_t>(
      1, static_cast<std::size_t>(lp.step() / (cco.step * (1.0 + lp.radius() * kmax))));
  std::vector<FlatPoint> path;
  double min_c = 1e300;
  int collided = 0;
  // Realise a waypoint chain (consecutive pairs joined by RS words) as one curvature-continuous
  // path: greedy groups of consecutive words, each realised between its pinned end configurations
  // (the RS waypoint; kappa = the RS curvature there when both sides agree, else 0). A group whose
  // realisation does not converge or collides grows by one word (more freedom, a different shape).
  // Fallback when the CC realisation of a word does not converge (it fails on near-straight words
  // with small lateral offsets): the canonical-curve combination of §6.2 between the same pinned
  // configurations, kept only when admissible (curvature, sharpness, regularity). Its endpoints are
  // exact, so the chain stays curvature-continuous.
  auto flicRealise = [&](const FlatConfig& a, const FlatConfig& b) -> std::vector<FlatPoint> {
    const FlatLocalPath local(a, b);
    if (local.degenerate()) return {};
    double regularity = 0.0;
    std::vector<FlatPoint> pts = local.sample(cco.step, lp.radius(), &regularity);
    if (!local.admissible(pts, regularity, kmax, cco.sigma_max)) return {};
    return pts;
  };
  auto realise = [&](const std::vector<FlatConfig>& wps) {
    const std::size_t n = wps.size() - 1;
    std::vector<std::vector<CurvatureSegment>> words(n);
    for (std::size_t i = 0; i < n; ++i) {
      FlatConfig a = wps[i], b = wps[i + 1];
      a.kappa = 0.0;
      b.kappa = 0.0;
      words[i] = planning_internal::rsWord(a, b, rho);
      if (!options_.allow_reverse)
        for (const CurvatureSegment& c : words[i]) if (c.dir < 0) return false;
    }
    std::vector<FlatConfig> pin = wps;
    pin.front() = qs;
    pin.back() = qg;
    for (std::size_t i = 1; i < n; ++i) {
      const auto &l = words[i - 1], &r = words[i];
      pin[i].kappa = (!l.empty() && !r.empty() && std::abs(l.back().kappa - r.front().kappa) < 1e-12 &&
                      l.back().dir == r.front().dir) ? r.front().kappa : 0.0;
    }
    std::vector<FlatPoint> out;
    double mc = 1e300;
    std::size_t i = 0;
    while (i < n) {
      bool done = false;
      for (std::size_t j = i; j < n && !done; ++j) {
        std::vector<CurvatureSegment> word;
        for (std::size_t k = i; k <= j; ++k) word.insert(word.end(), words[k].begin(), words[k].end());
        std::vector<FlatPoint> pts = ccRealise(pin[i], pin[j + 1], word, cco);
        if (pts.empty()) pts = flicRealise(pin[i], pin[j + 1]);
        if (pts.empty()) continue;
        double c_min = 1e300;
        bool free = true;
        for (std::size_t k = 0; k < pts.size() && free; ++k) {
          if (k % check_every != 0 && k + 1 != pts.size()) continue;
          const double c = lp.clearance(pts[k].config());
          free = c >= options_.safety_margin_m;
          c_min = std::min(c_min, c);
        }
        if (!free) { ++collided; continue; }
        mc = std::min(mc, c_min);
        const double off = out.empty() ? 0.0 : out.back().s;
        const bool skip_first = !out.empty() && out.back().dir == pts.front().dir;
        for (std::size_t k = skip_first ? 1 : 0; k < pts.size(); ++k) {
          pts[k].s += off;
          out.push_back(pts[k]);
        }
        i = j + 1;
        done = true;
      }
      if (!done) return false;
    }
    path = std::move(out);
    min_c = mc;
    return true;
  };
  bool found = planning_internal::wordValid(lp, qs, planning_internal::rsWord(qs, qg, rho), options_.safety_margin_m) &&
               realise({qs, qg});
  if (found) res.stage = "cc-rs-direct";
  long total_iters = 0;
  for (int attempt = 0; !found && attempt < options_.max_attempts && !hardStop(); ++attempt) {
    planning_internal::RsSearchOptions ro;
    ro.rho = rho;
    ro.extra_margin = (attempt % 2 == 1) ? 0.03 : 0.0;  // retry with room for the clothoid transitions
    ro.max_iterations = options_.search_iterations;
    ro.shortcut_iterations = options_.smoothing_iterations;
    long iters = 0;
    std::vector<FlatConfig> wps = planning_internal::rsSearch(lp, rng, g.origin, Vec2(gx1, gy1), qs, qg, ro, hardStop, &iters);
    total_iters += iters;
    if (wps.size() < 2) continue;
    planning_internal::rsShortcut(lp, rng, wps, ro, hardStop);
    if (hardStop()) break;
    found = realise(wps);
    if (std::getenv("PLAN_DEBUG"))
      std::fprintf(stderr, "attempt %d: %ld iterations, %zu waypoints, realised %d, collided %d, t=%.0f ms\n", attempt,
                   iters, wps.size(), static_cast<int>(found), collided, (clock.now() - t0) * 1e3);
    if (found) res.stage = attempt == 0 ? "cc-rs" : "cc-rs(retry " + std::to_string(attempt) + ")";
  }
  if (!found) {
    res.stage.clear();
    if (cancelled()) return finish(PlanStatus::kCancelled, "planning cancelled");
    if (clock.now() > deadline)
      return finish(PlanStatus::kTimeout, fmt("no path found within the budget of %.0f ms", budget * 1e3));
    return finish(PlanStatus::kNoPath,
                  fmt("no path found in %.0f attempts (%.0f search iterations, %.0f curvature-continuous "
                      "realisations collided)", options_.max_attempts, static_cast<double>(total_iters), collided));
  }
  if (cancelled()) return finish(PlanStatus::kCancelled, "planning cancelled");

  // ---- Metrics ---------------------------------------------------------------------------------
  double max_k = 0.0, max_jump = 0.0;
  int cusps = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    max_k = std::max(max_k, std::abs(path[i].kappa));
    if (i == 0) continue;
    if (path[i].dir != path[i - 1].dir) ++cusps;
    // A jump = a change of kappa beyond what the sharpness bound allows over the sample spacing.
    const double excess = std::abs(path[i].kappa - path[i - 1].kappa) - cco.sigma_max * (path[i].s - path[i - 1].s);
    if (excess > 1e-9) max_jump = std::max(max_jump, excess);
  }
  SpeedLimits lim = speedLimitsFrom(model_->params().limits);
  if (options_.v_max > 0) lim.v_max = options_.v_max;
  if (options_.v_reverse_max > 0) lim.v_reverse_max = options_.v_reverse_max;
  if (options_.a_max > 0) lim.a_max = options_.a_max;
  if (options_.j_max > 0) lim.j_max = options_.j_max;
  if (options_.a_lat_max > 0) lim.a_lat_max = options_.a_lat_max;
  if (options_.phi_rate_max > 0) lim.phi_rate_max = options_.phi_rate_max;
  Result<Trajectory> traj = timeParameterise(path, *model_, lim, options_.dt);
  if (!traj.ok()) return finish(PlanStatus::kNoPath, "speed profile failed: " + traj.error().message);
  static std::atomic<std::uint64_t> counter{0};
  res.trajectory = std::move(traj.value());
  res.trajectory.id = (req.seed << 32) ^ (counter.fetch_add(1) + 1);
  res.length_m = path.back().s;
  res.min_clearance_m = min_c;
  res.max_abs_curvature = max_k;
  res.max_curvature_jump = max_jump;
  res.cusps = cusps;
  return finish(PlanStatus::kExact, "path found (" + res.stage + ")");
}

}  // namespace bisnav
