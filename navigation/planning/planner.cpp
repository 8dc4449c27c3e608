// Two-step planner orchestration (tech-notes §6.1): validation, holonomic path, approximation by
// recursive subdivision with the steering method (+ stall repair), smoothing, speed profile.
#include "navigation/planning/planner.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "navigation/planning/internal/cc_search.hpp"
#include "navigation/planning/internal/disc_sweep.hpp"
#include "navigation/planning/internal/local_planner.hpp"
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
      checker_(model_, field_, options.safety_margin_m) {
  if (model_ && field_ && field_->geometry.cells() > 0 && field_->dist.size() == field_->geometry.cells())
    coarse_ = std::make_shared<const planning_internal::CoarseFree>(planning_internal::CoarseFree::build(
        *field_, planning_internal::discRadiusAroundH(*model_, field_->geometry.resolution),
        std::max(field_->geometry.resolution, 0.2)));
}

Planner::~Planner() = default;

namespace {

constexpr double kNoCostBound = std::numeric_limits<double>::infinity();
// Smoothing: a connection whose RS word costs more than max_cost / kWordCostFloor is not
// realised (a filter: the CC realisation, measured, never costs less than its word).
constexpr double kWordCostFloor = 1.0;
constexpr double kConnectSlack = 0.02;  // m, how far a CC realisation may leave its RS word's sweep
constexpr double kFlicMaxTurning = 1.0;  // rad, total |turning| of an RS word below which §6.2 curves are tried

// Unique per plan (the path id the operator validates).
std::uint64_t nextPathId(std::uint64_t seed) {
  static std::atomic<std::uint64_t> counter{0};
  return (seed << 32) ^ (counter.fetch_add(1) + 1);
}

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

  // Already there (same pose and steering): a one-sample trajectory at standstill.
  if (std::hypot(qg.x - qs.x, qg.y - qs.y) < 1e-6 && std::abs(angleDiff(qg.tau, qs.tau)) < 1e-6 &&
      std::abs(qg.kappa - qs.kappa) < 1e-9) {
    TrajectorySample smp;
    smp.y = Vec2(qs.x, qs.y);
    smp.tau = qs.tau;
    smp.kappa = qs.kappa;
    smp.state = s0;
    smp.state.v = 0.0;
    res.trajectory.dt = options_.dt;
    res.trajectory.samples.push_back(smp);
    res.trajectory.id = nextPathId(req.seed);
    res.min_clearance_m = c_start;
    res.stage = "at-goal";
    return finish(PlanStatus::kExact, "already at the goal");
  }
  LocalPlanner lp(*model_, checker_, options_);
  // ---- Steps 1-3: holonomic heuristic, flat primitive search, steering-method connections ------
  // Budgeted by expansion / attempt counts (deterministic for a seed); the overall budget and the
  // cancel flag are hard stops only (-> TIMEOUT / CANCELLED, never a different path).
  std::mt19937_64 rng(req.seed * 0x9E3779B97F4A7C15ULL + 0x1234567ULL);
  auto hardStop = [&] { return cancelled() || clock.now() > deadline; };
  const double kmax = lp.kappaMax();
  const double rho = std::max(1.0, options_.rs_radius_factor) / kmax;
  const double v_cruise = options_.v_max > 0 ? options_.v_max : model_->params().limits.v_max;
  // Sharpness drivable at cruise speed with phi_dot <= phi_dot_max (preferred), and the sharpest
  // allowed (driven at sharpness_speed_mps; the speed profile slows down there).
  const double sigma_smooth = lp.dkappaMax() * std::clamp(options_.sharpness_speed_mps / std::max(v_cruise, 0.1), 0.0, 1.0);
  CcOptions cc_sharp;
  cc_sharp.kappa_max = kmax;
  cc_sharp.sigma_max = lp.dkappaMax();
  cc_sharp.word_kappa = 1.0 / rho;
  cc_sharp.step = std::clamp(options_.cc_step_m, 0.002, 0.05);
  CcOptions cc_smooth = cc_sharp;
  cc_smooth.sigma_max = sigma_smooth;
  const std::size_t check_every = std::max<std::size_t>(
      1, static_cast<std::size_t>(lp.step() / (cc_sharp.step * (1.0 + lp.radius() * kmax))));
  int collided = 0;
  planning_internal::DiscSweep sweep(lp, options_.safety_margin_m), word_sweep(lp, options_.safety_margin_m - kConnectSlack, 0.05);  // a filter: 5 cm floor
  planning_internal::CcSearchOptions so;
  so.sigma_max = lp.dkappaMax();
  so.sigma_smooth = sigma_smooth;
  so.kappa_max = kmax;
  so.rs_radius = 1.0 / kmax;
  so.allow_reverse = options_.allow_reverse;
  so.reverse_factor = std::max(1.0, options_.reverse_cost_factor);
  // A transition at sigma_max is driven at sharpness_speed_mps: it costs about the distance to
  // brake from cruise speed and to accelerate again.
  {
    const double a = options_.a_max > 0 ? options_.a_max : model_->params().limits.a_max;
    so.sharp_penalty = std::clamp(v_cruise * v_cruise / std::max(a, 0.1), 1.0, 10.0);
  }
  // Lattice scaled to the car: a primitive 0.4 wheelbase (0.4..1.5 m), cells half a primitive so
  // that successors leave their cell.
  so.primitive_m = std::clamp(0.4 * model_->wheelbase(), 0.4, 1.5);
  so.xy_cell_m = std::max(0.5 * so.primitive_m, 2.0 * g.resolution);
  so.max_expansions = options_.search_iterations;
  so.connect_range_m = std::max(8.0, 6.0 / kmax);
  so.cost_noise = req.seed == 1 ? 0.0 : 0.5;  // "search again": another seed, another path
  // The steering method between two flat configurations: the curvature-continuous realisation of
  // the RS word (cc_path.hpp), smooth sharpness first, then the sharpest; when it does not converge
  // (near-straight words with a small lateral offset), the canonical-curve combination of §6.2,
  // kept only when admissible. Endpoints exact; the result is footprint-checked.
  // max_cost: a connection costing more (the search's cost terms) is of no use to the caller
  // (smoothing): it is dropped before its sweep, and before its realisation when its RS word
  // already costs that much.
  auto connect = [&](const FlatConfig& a, const FlatConfig& b, double max_cost) -> std::vector<FlatPoint> {
    FlatConfig a0 = a, b0 = b;
    a0.kappa = b0.kappa = 0.0;
    // Forward-only: the shortest forward word (Dubins); the shortest RS word would mostly reverse.
    const std::vector<CurvatureSegment> word =
        options_.allow_reverse ? planning_internal::rsWord(a0, b0, rho) : planning_internal::dubinsWord(a0, b0, rho);
    if (!options_.allow_reverse)
      for (const CurvatureSegment& c : word) if (c.dir < 0) return {};
    // No word between distinct configurations: no connection (an empty word means "already there").
    if (word.empty() && (std::hypot(b0.x - a0.x, b0.y - a0.y) > 1e-9 || std::fabs(angleDiff(b0.tau, a0.tau)) > 1e-9)) return {};
    // Cost floors (smoothing only): the realisation costs at least its word (length, reverse,
    // cusps; measured: never less on TPCAP / MovingAI), and the sharp one (attempt 1) one sharp
    // transition more when its curvature has to change at all.
    const bool bounded = std::isfinite(max_cost);
    double word_cost = 0.0;
    bool kappa_changes = false;
    if (bounded) {
      double k_prev = a.kappa;
      for (std::size_t k = 0; k < word.size(); ++k) {
        word_cost += word[k].length * (word[k].dir < 0 ? so.reverse_factor : 1.0);
        if (k > 0 && word[k].dir != word[k - 1].dir) word_cost += so.cusp_penalty_m;
        if (word[k].length > 1e-9 && std::abs(word[k].kappa - k_prev) > 1e-9) kappa_changes = true;
        if (word[k].length > 1e-9) k_prev = word[k].kappa;
      }
      if (std::abs(b.kappa - k_prev) > 1e-9) kappa_changes = true;
      if (kWordCostFloor * word_cost >= max_cost) return {};
    }
    // Cheap filter first: the realisation stays within a few cm of its RS word, so a word that
    // collides with room to spare is not realised at all.
    if (!planning_internal::wordValid(word_sweep, a0, word)) return {};
    double turning = 0.0;
    for (const CurvatureSegment& c : word) turning += std::abs(c.kappa) * c.length;
    for (int attempt = 0; attempt < 3; ++attempt) {
      std::vector<FlatPoint> pts;
      if (attempt == 0) pts = ccRealise(a, b, word, cc_smooth);
      else if (attempt == 1) {
        if (bounded && kappa_changes && kWordCostFloor * word_cost + so.sharp_penalty >= max_cost) continue;
        pts = ccRealise(a, b, word, cc_sharp);
      } else {
        // Smoothing does without them (costly to sample, they almost never shorten a chain).
        if (bounded) return {};
        // The §6.2 curves serve the near-straight words the realisation misses; costly, so only those.
        if (turning > kFlicMaxTurning) return {};
        const FlatLocalPath local(a, b);
        if (local.degenerate()) return {};
        double regularity = 0.0;
        pts = local.sample(cc_sharp.step, lp.radius(), &regularity);
        if (!local.admissible(pts, regularity, kmax, cc_sharp.sigma_max)) return {};
        if (!options_.allow_reverse && local.direction() < 0) return {};
      }
      if (pts.empty()) continue;
      if (std::isfinite(max_cost) && planning_internal::legCost(pts, so) >= max_cost) continue;
      // Certified sweep (disc_sweep.hpp): every pose between the checks clears the margin (poses
      // between samples interpolated linearly: the samples are 1 cm apart).
      bool free = sweep.reset(pts[0].config());
      for (std::size_t k = 1; k < pts.size() && free; ++k) {
        const FlatPoint &p0 = pts[k - 1], &p1 = pts[k];
        const double ds = p1.s - p0.s;
        free = sweep.advance(ds + lp.shiftPerKappa() * std::abs(p1.kappa - p0.kappa),
                             ds * std::max(std::abs(p0.kappa), std::abs(p1.kappa)), [&](double f) {
                               return FlatConfig{p0.p.x() + f * (p1.p.x() - p0.p.x()), p0.p.y() + f * (p1.p.y() - p0.p.y()),
                                                 p0.tau + f * angleDiff(p1.tau, p0.tau), p0.kappa + f * (p1.kappa - p0.kappa)};
                             });
      }
      if (free) free = sweep.settle(pts.back().config());
      if (free) return pts;
      ++collided;
    }
    return {};
  };

  planning_internal::CcSearchResult sr;
  std::vector<FlatPoint> direct = connect(qs, qg, kNoCostBound);
  // Reverse priced above the default (a replan among people, replan_planner.hpp): a direct connection
  // that reverses is left to the search, which weighs it against backing out less.
  if (so.reverse_factor > PlannerOptions{}.reverse_cost_factor &&
      std::any_of(direct.begin(), direct.end(), [](const FlatPoint& p) { return p.dir < 0; }))
    direct.clear();
  if (!direct.empty()) {
    sr.waypoints = {qs, qg};
    sr.legs.push_back(std::move(direct));
    res.stage = "direct";
  } else {
    // Step 1: the holonomic distance-to-goal of H (after the direct connection, which needs none);
    // no holonomic path = no path at all.
    const planning_internal::HolonomicHeuristic hol(*coarse_, Vec2(qg.x, qg.y));
    if (!hol.reachable(Vec2(qs.x, qs.y)))
      return finish(PlanStatus::kNoPath, fmt("goal unreachable: no free corridor of width %.2f m joins start and goal",
                                             2 * planning_internal::discRadiusAroundH(*model_, g.resolution)));
    sr = planning_internal::ccSearch(lp, *field_, hol, qs, qg, so, rng, connect, hardStop);
    if (sr.unreachable)
      return finish(PlanStatus::kNoPath, "goal unreachable: no holonomic path for the car's centre disc joins start and goal");
    res.stage = "cc-search";
  }
  if (sr.legs.empty()) {
    if (cancelled()) return finish(PlanStatus::kCancelled, "planning cancelled");
    if (clock.now() > deadline)
      return finish(PlanStatus::kTimeout, fmt("no path found within the budget of %.0f ms", budget * 1e3));
    return finish(PlanStatus::kNoPath,
                  fmt("no path found in %.0f search expansions (%.0f steering connections collided)",
                      static_cast<double>(sr.expansions), collided));
  }
  // Smoothing (paper §2.4): shortcuts with the steering method between waypoints of the chain,
  // kept when they cost less (length, reverse, cusps, sharp transitions) and are collision-free.
  planning_internal::shortcutLegs(sr, connect, so, options_.smoothing_iterations, hardStop);
  if (cancelled()) return finish(PlanStatus::kCancelled, "planning cancelled");
  std::vector<FlatPoint> path = planning_internal::joinLegs(sr.legs);
  // Guard: the exact footprint (FootprintChecker's disc cover) at every sample <= lp.step() of body
  // motion apart; min_c = the minimum of the exact clearances. Per disc, a look-up is skipped where
  // its last exact value less sqrt2 x the body motion since (the field is sqrt2-Lipschitz,
  // local_planner.hpp) is already >= the running minimum: such a disc cannot lower it, so min_c is
  // exactly the minimum over all discs and samples.
  double min_c = 1e300, moved = 0.0;
  {
    const std::vector<Vec2>& discs = checker_.discCentres();
    const double disc_r = checker_.discRadius();
    std::vector<double> last(discs.size(), -1e300), at_move(discs.size(), 0.0);
    auto guard = [&](const FlatConfig& q) {
      const Pose2 pose = lp.poseOf(q);
      if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta)) {
        min_c = std::min(min_c, -disc_r);  // as FootprintChecker::clearance
        return;
      }
      const double co = std::cos(pose.theta), si = std::sin(pose.theta);
      for (std::size_t i = 0; i < discs.size(); ++i) {
        if (last[i] - planning_internal::kFieldLipschitz * (moved - at_move[i]) >= min_c) continue;
        const Vec2& d = discs[i];
        last[i] = field_->at(Vec2(pose.x + co * d.x() - si * d.y(), pose.y + si * d.x() + co * d.y())) - disc_r;
        at_move[i] = moved;
        min_c = std::min(min_c, last[i]);
      }
    };
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (k > 0) {
        const FlatPoint &p0 = path[k - 1], &p1 = path[k];
        moved += std::abs(p1.s - p0.s) * (1.0 + lp.radius() * std::max(std::abs(p0.kappa), std::abs(p1.kappa))) +
                 lp.shiftPerKappa() * std::abs(p1.kappa - p0.kappa);
      }
      if (k % check_every == 0 || k + 1 == path.size()) guard(path[k].config());
    }
  }
  if (min_c < options_.safety_margin_m)  // never: every leg was checked; kept as a guard
    return finish(PlanStatus::kNoPath, fmt("internal: path clearance %.3f m below the margin", min_c));

  // ---- Metrics ---------------------------------------------------------------------------------
  double max_k = 0.0, max_jump = 0.0;
  int cusps = 0;
  for (std::size_t i = 0; i < path.size(); ++i) {
    max_k = std::max(max_k, std::abs(path[i].kappa));
    if (i == 0) continue;
    if (path[i].dir != path[i - 1].dir) ++cusps;
    // A jump = a change of kappa beyond what the sharpness bound allows over the sample spacing.
    // (within the realisation's acceptance tolerance of 1e-6 relative)
    const double excess = std::abs(path[i].kappa - path[i - 1].kappa) - cc_sharp.sigma_max * (1.0 + 1e-6) * (path[i].s - path[i - 1].s);
    if (excess > 1e-9) max_jump = std::max(max_jump, excess);
  }
  SpeedLimits lim = speedLimitsFrom(model_->params().limits);
  if (options_.v_max > 0) lim.v_max = options_.v_max;
  if (options_.v_reverse_max > 0) lim.v_reverse_max = options_.v_reverse_max;
  if (options_.a_max > 0) lim.a_max = options_.a_max;
  if (options_.j_max > 0) lim.j_max = options_.j_max;
  if (options_.a_lat_max > 0) lim.a_lat_max = options_.a_lat_max;
  if (options_.phi_rate_max > 0) lim.phi_rate_max = options_.phi_rate_max;
  Result<Trajectory> traj = timeParameterise(path, *model_, lim, options_.dt, req.start.v);
  if (!traj.ok()) return finish(PlanStatus::kNoPath, "speed profile failed: " + traj.error().message);
  res.trajectory = std::move(traj.value());
  res.trajectory.id = nextPathId(req.seed);
  res.length_m = path.back().s;
  res.min_clearance_m = min_c;
  res.max_abs_curvature = max_k;
  res.max_curvature_jump = max_jump;
  res.cusps = cusps;
  return finish(PlanStatus::kExact, "path found (" + res.stage + ")");
}

}  // namespace bisnav
