#include "server/runtime/replan_planner.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "navigation/mapping/distance_field.hpp"
#include "server/runtime/mission_runner.hpp"

namespace bisnav {

namespace {
constexpr long kCrowdSearchIterations = 200000;  // a crowd detour's search budget (0.03-1.1 s, see replan_planner.hpp)
}  // namespace

double reverseLength(const Trajectory& t) {
  double len = 0.0;
  for (std::size_t i = 1; i < t.samples.size(); ++i)
    if (t.samples[i - 1].direction < 0)
      len += std::hypot(t.samples[i].state.x - t.samples[i - 1].state.x, t.samples[i].state.y - t.samples[i - 1].state.y);
  return len;
}

ReplanOutcome planReplan(const std::shared_ptr<const VehicleModel>& model, const OccupancyGrid& stored,
                         const DistanceField& stored_field, const std::vector<ScanAt>& scans, const PlanRequest& request,
                         const PlannerOptions& options, const ReplanPolicy& policy, int remembered_tracks) {
  ReplanOutcome out;
  const FootprintBox box = FootprintBox::of(model->params().footprint);
  // The car stands where it stands: stored cells under its footprint at the start are a map or
  // localisation error (the estimate a few cm into a parked car's mapped cells). With them every attempt
  // was INVALID_START, whatever the margins, and the car held for good (uni_examples seed 16, session 16:
  // nose-in at a parked row from t = 49 s, 62 replans, none valid). Only then (the footprint's clearance
  // on the stored map below 0) they are freed for the replan, with the reach of the planner's disc cover
  // beyond the box (FootprintChecker: discs of radius max(0.05 m, one cell) on the outline) and half a
  // cell; every other cell stays, so the way out keeps clear of the rest of the parked car. A car merely
  // near a parked car (clearance >= 0) keeps every cell: freed cells beside the start would let a path
  // cut through a corner there.
  OccupancyGrid stored_here;
  DistanceField field_here;
  const OccupancyGrid* st = &stored;
  const DistanceField* sf = &stored_field;
  const std::shared_ptr<const DistanceField> stored_view(std::shared_ptr<const DistanceField>{}, &stored_field);
  if (FootprintChecker(model, stored_view).clearance(request.start.pose()) < 0.0) {
    OccupancyGrid g = stored;
    const double grow = std::max(0.05, g.geometry.resolution) + 0.5 * g.geometry.resolution;
    if (freeFootprint(g, box, request.start.pose(), grow) > 0) {
      stored_here = std::move(g);
      field_here = buildDistanceField(stored_here);
      st = &stored_here;
      sf = &field_here;
      out.freed_start = true;
    }
  }
  const std::vector<Pose2> keep_clear{request.start.pose(), request.goal};
  const auto attempt = [&](const std::shared_ptr<const DistanceField>& field, const PlannerOptions& po, double margin) {
    PlanResult r = Planner(model, field, po).plan(request);
    out.attempts.push_back({margin, po.safety_margin_m, !po.allow_reverse, r.status, r.message, margin < 0.0,
                            po.reverse_cost_factor});
    return r;
  };
  // An attempt, and when its start or goal is invalid (the car within its safety margin of something
  // there), the same without the safety margin: the car must be able to leave where it stands, and
  // someone standing by the goal now (the cells kept clear end one cell beyond the footprint) must not
  // make the goal unreachable; the avoidance deals with whoever is still there on arrival.
  const auto attemptFromHere = [&](const std::shared_ptr<const DistanceField>& f, const PlannerOptions& po, double margin) {
    PlanResult r = attempt(f, po, margin);
    if ((r.status != PlanStatus::kInvalidStart && r.status != PlanStatus::kInvalidGoal) || po.safety_margin_m <= 0.0)
      return r;
    PlannerOptions no_margin = po;
    no_margin.safety_margin_m = 0.0;
    return attempt(f, no_margin, margin);
  };
  std::shared_ptr<const DistanceField> field;
  const double full = std::max(0.0, policy.people_margin_m);
  if (!policy.crowd.empty()) {
    RecentObstacleOptions ro = policy.obstacles;
    ro.live_margin_m = full;
    OccupancyGrid grid = withRecentObstacles(*st, scans, box, keep_clear, ro, sf);
    markDiscs(grid, policy.crowd, policy.crowd_radius_m, box, keep_clear, ro.clear_grow_m);
    field = std::make_shared<const DistanceField>(buildDistanceField(grid));
    PlannerOptions wide = options;  // a way round a crowd is often a loop round a row (see forward_search_iterations)
    wide.search_iterations = std::max(options.search_iterations, kCrowdSearchIterations);
    wide.reverse_cost_factor = std::max(wide.reverse_cost_factor, policy.people_reverse_factor);
    // With reversing allowed first (the planner's own choice, e.g. back into the aisle the car came
    // from) unless the reverse gate holds or it reverses farther than crowd_max_reverse_m; then forward only.
    out.people_margin_m = full;
    bool done = false;
    if (options.allow_reverse && !policy.forward_first) {
      PlanResult r = attemptFromHere(field, wide, full);
      if (r.status == PlanStatus::kExact) out.reverse_m = reverseLength(r.trajectory);
      const double bound = std::min(policy.max_reverse_m, policy.crowd_max_reverse_m);
      if (r.status == PlanStatus::kCancelled || (r.status == PlanStatus::kExact && out.reverse_m <= bound)) {
        out.result = std::move(r);
        done = true;
      }
    }
    if (!done) {
      PlannerOptions fo = wide;
      fo.allow_reverse = false;
      out.result = attemptFromHere(field, fo, full);
      out.forward_only = out.result.status == PlanStatus::kExact;
      if (out.forward_only) out.reverse_m = 0.0;
    }
    out.crowd_detour = out.result.status == PlanStatus::kExact;
    if (out.crowd_detour && policy.max_length_m > 0.0 && out.result.length_m > policy.max_length_m) {
      out.crowd_detour = false;
      out.result.status = PlanStatus::kNoPath;
      out.result.trajectory = {};
      out.result.message = "rejected: the detour round the crowd is " + std::to_string(out.result.length_m) +
                           " m, longer than the bound " + std::to_string(policy.max_length_m) + " m";
    }
    if (out.crowd_detour || !policy.crowd_fallback) return out;
    out.forward_only = false;  // no way round the remembered crowd: the ordinary sequence below
    out.reverse_m = 0.0;
  }
  std::vector<double> margins{full};
  if (full > 0.0) margins.insert(margins.end(), {0.5 * full, 0.0});
  // The obstacle grid of each people margin, built once (forward_first searches the margins twice).
  std::vector<std::shared_ptr<const DistanceField>> fields(margins.size());
  // The people-margin sequence (and the no-safety-margin retry of an invalid start) with `base`.
  const auto search = [&](const PlannerOptions& base) {
    for (std::size_t i = 0; i < margins.size(); ++i) {
      const double margin = margins[i];
      if (!fields[i]) {
        RecentObstacleOptions ro = policy.obstacles;
        ro.live_margin_m = margin;
        fields[i] = std::make_shared<const DistanceField>(
            buildDistanceField(withRecentObstacles(*st, scans, box, keep_clear, ro, sf)));
      }
      field = fields[i];
      // The no-safety-margin retry only once the people are kept at 0 (the last margin).
      out.result = margin <= 0.0 ? attemptFromHere(field, base, margin) : attempt(field, base, margin);
      out.people_margin_m = margin;
      if (out.result.status == PlanStatus::kExact || out.result.status == PlanStatus::kCancelled) break;
    }
  };
  const bool tried_forward = policy.forward_first && options.allow_reverse;
  if (tried_forward) {
    PlannerOptions fo = options;
    fo.allow_reverse = false;
    search(fo);
    if (out.result.status == PlanStatus::kExact || out.result.status == PlanStatus::kCancelled) {
      out.forward_only = out.result.status == PlanStatus::kExact;
      return out;
    }
    // No forward plan around the people of the recent scans (in a dense crowd the overlay fills the lane
    // ahead: students001 seed 1, every forward attempt NO_PATH / INVALID_START): forward-only on the
    // stored map alone. The people move; the avoidance, the governor and the creep handle them on the way,
    // while a plan that starts in reverse could not move at all under the gate.
    const auto stored_only = std::make_shared<const DistanceField>(*sf);
    PlannerOptions fs = fo;
    fs.search_iterations = std::max(fo.search_iterations, policy.forward_search_iterations);
    out.result = attemptFromHere(stored_only, fs, -1.0);
    if (out.result.status == PlanStatus::kExact || out.result.status == PlanStatus::kCancelled) {
      out.forward_only = out.stored_only = out.result.status == PlanStatus::kExact;
      out.people_margin_m = 0.0;
      return out;
    }
  }
  search(options);
  if (out.result.status != PlanStatus::kExact) return out;
  out.reverse_m = reverseLength(out.result.trajectory);
  if (out.reverse_m <= policy.max_reverse_m) return out;
  PlannerOptions fo = options;
  fo.safety_margin_m = out.attempts.back().safety_margin_m;
  fo.allow_reverse = false;
  PlanResult f;  // the forward-only search above found none: do not repeat it
  f.status = PlanStatus::kNoPath;
  if (!tried_forward) f = attempt(field, fo, out.people_margin_m);
  if (f.status != PlanStatus::kExact && policy.people_reverse_factor > fo.reverse_cost_factor) {
    // No forward plan: the way that backs out least (reverse priced people_reverse_factor per metre), kept
    // when it reverses at most max_reverse_m (the gate then lets it reverse into space seen free only).
    // Whoever is remembered: nobody remembered now is not nobody behind a car that reverses blind for a
    // minute (aggressive seed 12, session 14: a 52.9 m reverse kept, a pedestrian walked in behind).
    PlannerOptions so = fo;
    so.allow_reverse = true;
    so.reverse_cost_factor = policy.people_reverse_factor;
    PlanResult s = attempt(field, so, out.people_margin_m);
    const double sr = s.status == PlanStatus::kExact ? reverseLength(s.trajectory) : 0.0;
    if (s.status == PlanStatus::kExact && sr <= policy.max_reverse_m) {
      out.result = std::move(s);
      out.reverse_m = sr;
      out.short_reverse = true;
      return out;
    }
  }
  if (f.status == PlanStatus::kExact) {
    out.result = std::move(f);
    out.forward_only = true;
  } else {
    // Whoever is remembered (session 14): nobody remembered now is not nobody behind the car for the
    // minutes a long blind reverse takes (zara01 seed 7 with the walk-in replay: a 64 m reverse kept, three
    // contacts with people who walked in behind it). The car holds; the monitor asks again.
    out.rejected_reverse = true;
    out.result.status = PlanStatus::kNoPath;
    out.result.trajectory = {};
    out.result.message = "rejected: reverses " + std::to_string(out.reverse_m) + " m (front laser only; bound " +
                         std::to_string(policy.max_reverse_m) + " m), no forward plan, " +
                         std::to_string(remembered_tracks) + " pedestrian(s) remembered around the car";
  }
  return out;
}

ReplanPolicy replanPolicyFor(const MissionRunner* runner, const ReplanRequest& request, double people_margin_m,
                             double max_reverse_m, long forward_search_iterations) {
  ReplanPolicy policy;
  if (request.crowd.n > 0) {
    const CrowdDetourOptions crowd = runner ? runner->options().crowd_detour : CrowdDetourOptions{};
    policy.crowd.assign(request.crowd.positions.begin(), request.crowd.positions.begin() + request.crowd.n);
    policy.crowd_radius_m = crowd.disc_radius_m;
    policy.max_length_m = request.remaining_m + crowd.max_extra_m;
    policy.crowd_fallback = request.reason != ReplanReason::kCrowdAhead;
    policy.crowd_max_reverse_m = crowd.max_reverse_m;
  }
  policy.people_margin_m = people_margin_m;
  policy.max_reverse_m = max_reverse_m;
  policy.forward_search_iterations = forward_search_iterations;
  policy.forward_first = runner != nullptr && runner->hasStaticMap() && runner->latestTelemetry().out_of_view_near > 0;
  return policy;
}

}  // namespace bisnav
