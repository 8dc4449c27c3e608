// Two-step planner orchestration (tech-notes §6.1): validation, holonomic path, approximation by
// recursive subdivision with the steering method (+ stall repair), smoothing, speed profile.
#include "navigation/planning/planner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>

#include "navigation/planning/internal/local_planner.hpp"
#include "navigation/planning/internal/reachability.hpp"
#include "navigation/planning/speed_profile.hpp"

namespace bisnav {

using planning_internal::LocalPlanner;
using planning_internal::LocalSegment;
using planning_internal::SearchContext;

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

// Point at arc length u along a polyline of holonomic configurations (kappa = 0).
FlatConfig alongPolyline(const std::vector<FlatConfig>& poly, const std::vector<double>& cum, double u) {
  const std::size_t n = poly.size();
  if (u <= 0) return poly.front();
  if (u >= cum.back()) return poly.back();
  const std::size_t i = static_cast<std::size_t>(std::upper_bound(cum.begin(), cum.end(), u) - cum.begin()) - 1;
  const std::size_t k = std::min(i, n - 2);
  const double len = cum[k + 1] - cum[k], t = len > 0 ? (u - cum[k]) / len : 0.0;
  const FlatConfig &a = poly[k], &b = poly[k + 1];
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), wrapAngle(a.tau + t * angleDiff(b.tau, a.tau)),
          a.kappa + t * (b.kappa - a.kappa)};
}

double holoDist(const FlatConfig& a, const FlatConfig& b, double radius) {
  return std::hypot(b.x - a.x, b.y - a.y) + radius * std::abs(angleDiff(b.tau, a.tau));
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

  std::mt19937_64 rng(req.seed * 0x9E3779B97F4A7C15ULL + 0x1234567ULL);
  double sub_deadline = deadline;
  SearchContext ctx;
  ctx.lp = &lp;
  ctx.rng = &rng;
  ctx.lo = g.origin;
  ctx.hi = Vec2(gx1, gy1);
  ctx.stop = [&] { return cancelled() || clock.now() > std::min(deadline, sub_deadline); };
  auto timeLeft = [&] { return deadline - clock.now(); };

  // ---- Step 1+2: holonomic path, approximation by subdivision --------------------------------
  // approx(a, b) of §6.1 step 2 along a polyline of configurations: keep SM(G(a), G(b)) if it is
  // admissible and collision-free, else split at the middle; below min_subdivision_m the section
  // stalls and is repaired by the flat-space search (§6.2 mitigation). Appends nodes to `out`
  // (whose last node is G(0)).
  auto approximate = [&](const std::vector<FlatConfig>& poly, const std::vector<double>& cum,
                         std::vector<FlatConfig>& out, int* repairs) {
    std::vector<std::pair<double, double>> todo{{0.0, cum.back()}};
    while (!todo.empty()) {
      if (ctx.stop()) return false;
      auto [a, b] = todo.back();
      todo.pop_back();
      const FlatConfig qa = out.back(), qb = alongPolyline(poly, cum, b);
      if (lp.connect(qa, qb)) { out.push_back(qb); continue; }
      if (b - a > options_.min_subdivision_m) {
        const double mid = 0.5 * (a + b);
        todo.push_back({mid, b});
        todo.push_back({a, mid});
        continue;
      }
      // Stall (§6.2 caution: e.g. a curvature jump or a lateral move of the step-1 path). First
      // skip ahead / back off along the same path: a longer local path absorbs the jump.
      bool bridged = false;
      for (int back = 0; back <= 3 && !bridged; ++back) {
        if (out.size() < static_cast<std::size_t>(back) + 1) break;
        const FlatConfig from = out[out.size() - 1 - static_cast<std::size_t>(back)];
        for (double d : {0.3, 0.7, 1.2, 2.0, 3.0, 4.5}) {
          const double b2 = std::min(cum.back(), b + d);
          if (!lp.connect(from, alongPolyline(poly, cum, b2))) { if (b2 >= cum.back()) break; continue; }
          out.resize(out.size() - static_cast<std::size_t>(back));
          out.push_back(alongPolyline(poly, cum, b2));
          while (!todo.empty() && todo.back().second <= b2) todo.pop_back();
          if (!todo.empty()) todo.back().first = b2;
          bridged = true;
          break;
        }
      }
      if (bridged) continue;
      if (++*repairs > 6) return false;
      double b2 = std::min(cum.back(), b + 1.5);
      while (!todo.empty() && todo.back().second <= b2) todo.pop_back();
      if (!todo.empty()) todo.back().first = b2; else b2 = cum.back();
      const FlatConfig qb2 = alongPolyline(poly, cum, b2);
      const double saved = sub_deadline;
      sub_deadline = clock.now() + 0.25 * timeLeft();
      std::vector<FlatConfig> rep = planning_internal::flatSearch(ctx, qa, qb2);
      sub_deadline = saved;
      if (rep.size() < 2) return false;
      out.insert(out.end(), rep.begin() + 1, rep.end());
    }
    return true;
  };

  std::vector<FlatConfig> nodes;
  if (lp.connect(qs, qg)) {
    nodes = {qs, qg};
    res.stage = "two-step";
  }
  // Retry both variants with fresh random draws until the budget is spent.
  for (int attempt = 0; nodes.empty() && !ctx.stop(); ++attempt) {
    sub_deadline = clock.now() + (attempt == 0 ? 0.4 : 0.2) * timeLeft();
    std::vector<FlatConfig> holo = planning_internal::holonomicPath(ctx, qs, qg);
    if (!holo.empty()) {
      // Straight shortcuts of the holonomic path.
      for (int it = 0; it < 60 && holo.size() > 2 && !ctx.stop(); ++it) {
        std::uniform_int_distribution<std::size_t> pick(0, holo.size() - 1);
        std::size_t i = pick(rng), j = pick(rng);
        if (i > j) std::swap(i, j);
        if (j < i + 2) continue;
        if (lp.straight(holo[i], holo[j])) holo.erase(holo.begin() + static_cast<std::ptrdiff_t>(i) + 1, holo.begin() + static_cast<std::ptrdiff_t>(j));
      }
      holo.front() = qs;
      holo.back() = qg;
      std::vector<double> cum(holo.size(), 0.0);
      for (std::size_t i = 1; i < holo.size(); ++i) cum[i] = cum[i - 1] + holoDist(holo[i - 1], holo[i], lp.radius());
      std::vector<FlatConfig> out{qs};
      int repairs = 0;
      if (approximate(holo, cum, out, &repairs)) {
        nodes = std::move(out);
        res.stage = repairs > 0 ? "two-step+repair" : "two-step";
      }
    }
    // RS-guided variant: the step-1 path is a Reeds-Shepp path (feasible, curvature jumps) with a
    // slightly larger radius, approximated piece by piece (cusps kept as nodes).
    if (nodes.empty() && !ctx.stop()) {
      sub_deadline = clock.now() + 0.5 * timeLeft();
      const double rho = 1.1 / lp.kappaMax();
      std::vector<planning_internal::GuidePiece> guide = planning_internal::reedsSheppGuide(ctx, qs, qg, rho);
      std::vector<FlatConfig> out{qs};
      bool ok = !guide.empty();
      int repairs = 0;
      for (const auto& piece : guide) {
        if (!ok) break;
        ok = approximate(piece.pts, piece.cum, out, &repairs);
      }
      if (ok) {
        nodes = std::move(out);
        res.stage = repairs > 0 ? "rs-guided+repair" : "rs-guided";
      }
    }
    sub_deadline = deadline;
  }
  if (nodes.size() < 2) {
    res.stage.clear();
    if (cancelled()) return finish(PlanStatus::kCancelled, "planning cancelled");
    if (clock.now() > deadline)
      return finish(PlanStatus::kTimeout, fmt("no path found within the budget of %.0f ms", budget * 1e3));
    return finish(PlanStatus::kNoPath, "no path found");
  }

  // ---- Step 3: shortcut smoothing with the steering method ----------------------------------
  std::vector<LocalSegment> segs(nodes.size() - 1);
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i)
    if (!lp.connect(nodes[i], nodes[i + 1], &segs[i]))
      return finish(PlanStatus::kNoPath, "internal: search returned an invalid local path");
  for (int it = 0; it < options_.smoothing_iterations && nodes.size() > 2 && !cancelled() && clock.now() < deadline; ++it) {
    std::uniform_int_distribution<std::size_t> pick(0, nodes.size() - 1);
    std::size_t i = pick(rng), j = pick(rng);
    if (i > j) std::swap(i, j);
    if (j < i + 2) continue;
    double old_len = 0.0;
    for (std::size_t k = i; k < j; ++k) old_len += segs[k].length;
    LocalSegment seg;
    if (!lp.connect(nodes[i], nodes[j], &seg) || seg.length >= old_len) continue;
    nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(i) + 1, nodes.begin() + static_cast<std::ptrdiff_t>(j));
    segs.erase(segs.begin() + static_cast<std::ptrdiff_t>(i) + 1, segs.begin() + static_cast<std::ptrdiff_t>(j));
    segs[i] = std::move(seg);
  }
  if (cancelled()) return finish(PlanStatus::kCancelled, "planning cancelled");

  // ---- Assemble the dense path and its metrics -----------------------------------------------
  std::vector<FlatPoint> path;
  double min_c = 1e300, max_k = 0.0, max_jump = 0.0;
  int cusps = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const LocalSegment& sg = segs[i];
    const double off = path.empty() ? 0.0 : path.back().s;
    if (!path.empty()) {
      max_jump = std::max(max_jump, std::abs(sg.pts.front().kappa - path.back().kappa));
      if (sg.pts.front().dir != path.back().dir) ++cusps;
    }
    const bool same_dir = !path.empty() && sg.pts.front().dir == path.back().dir;
    for (std::size_t k = same_dir ? 1 : 0; k < sg.pts.size(); ++k) {
      FlatPoint f = sg.pts[k];
      f.s += off;
      max_k = std::max(max_k, std::abs(f.kappa));
      path.push_back(f);
    }
    min_c = std::min(min_c, sg.min_clearance);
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
