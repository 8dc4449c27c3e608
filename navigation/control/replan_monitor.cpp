#include "navigation/control/replan_monitor.hpp"

#include <cmath>

namespace bisnav {

std::string_view replanReasonName(ReplanReason r) {
  switch (r) {
    case ReplanReason::kNone: return "none";
    case ReplanReason::kFrozenTooLong: return "frozen_too_long";
    case ReplanReason::kBlocked: return "blocked";
    case ReplanReason::kDeviation: return "deviation";
    case ReplanReason::kEndNotReached: return "end_not_reached";
    case ReplanReason::kCrowdAhead: return "crowd_ahead";
  }
  return "?";
}

ReplanReason ReplanMonitor::update(const ReplanInputs& in, double dt) {
  const bool blocked = std::fabs(in.applied_speed) < opt_.blocked_speed && std::fabs(in.desired_speed) > opt_.blocked_desired_min;
  blocked_for_ = blocked ? blocked_for_ + dt : 0.0;
  end_for_ = in.at_end_not_arrived ? end_for_ + dt : 0.0;
  if (cooldown_ > 0.0) {
    cooldown_ -= dt;
    return ReplanReason::kNone;
  }
  ReplanReason r = ReplanReason::kNone;
  if (in.deviation > opt_.deviation_max) r = ReplanReason::kDeviation;
  else if (in.frozen_for_s > opt_.frozen_timeout_s) r = ReplanReason::kFrozenTooLong;
  else if (blocked_for_ > (in.people_near ? opt_.blocked_people_timeout_s : opt_.blocked_timeout_s)) r = ReplanReason::kBlocked;
  else if (end_for_ > opt_.end_timeout_s) r = ReplanReason::kEndNotReached;
  if (r != ReplanReason::kNone) {
    cooldown_ = opt_.cooldown_s;
    blocked_for_ = 0.0;
    end_for_ = 0.0;
  }
  return r;
}

}  // namespace bisnav
