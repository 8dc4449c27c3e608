#include "server/runtime/replan_planner.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "navigation/mapping/distance_field.hpp"

namespace bisnav {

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
  const std::vector<Pose2> keep_clear{Pose2{request.start.x, request.start.y, request.start.theta}, request.goal};
  const auto attempt = [&](const std::shared_ptr<const DistanceField>& field, const PlannerOptions& po, double margin) {
    PlanResult r = Planner(model, field, po).plan(request);
    out.attempts.push_back({margin, po.safety_margin_m, !po.allow_reverse, r.status, r.message});
    return r;
  };
  std::shared_ptr<const DistanceField> field;
  const double full = std::max(0.0, policy.people_margin_m);
  std::vector<double> margins{full};
  if (full > 0.0) margins.insert(margins.end(), {0.5 * full, 0.0});
  for (const double margin : margins) {
    RecentObstacleOptions ro = policy.obstacles;
    ro.live_margin_m = margin;
    field = std::make_shared<const DistanceField>(
        buildDistanceField(withRecentObstacles(stored, scans, box, keep_clear, ro, &stored_field)));
    out.result = attempt(field, options, margin);
    out.people_margin_m = margin;
    if (out.result.status == PlanStatus::kInvalidStart && margin <= 0.0 && options.safety_margin_m > 0.0) {
      PlannerOptions no_margin = options;
      no_margin.safety_margin_m = 0.0;
      out.result = attempt(field, no_margin, margin);
    }
    if (out.result.status == PlanStatus::kExact || out.result.status == PlanStatus::kCancelled) break;
  }
  if (out.result.status != PlanStatus::kExact) return out;
  out.reverse_m = reverseLength(out.result.trajectory);
  if (out.reverse_m <= policy.max_reverse_m) return out;
  PlannerOptions fo = options;
  fo.safety_margin_m = out.attempts.back().safety_margin_m;
  fo.allow_reverse = false;
  PlanResult f = attempt(field, fo, out.people_margin_m);
  if (f.status == PlanStatus::kExact) {
    out.result = std::move(f);
    out.forward_only = true;
  } else if (remembered_tracks > 0) {
    out.rejected_reverse = true;
    out.result.status = PlanStatus::kNoPath;
    out.result.trajectory = {};
    out.result.message = "rejected: reverses " + std::to_string(out.reverse_m) +
                         " m (front laser only), no forward plan, and " + std::to_string(remembered_tracks) +
                         " pedestrian(s) remembered around the car";
  }
  return out;
}

}  // namespace bisnav
