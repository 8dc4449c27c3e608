#pragma once
// Replanning triggers (issue "Replanning", beyond the paper: its future work). Ask for a new plan from
// the current state to the same goal when
//   * the nominal position has stayed frozen longer than frozen_timeout_s,
//   * the car is blocked: the avoidance keeps |V| < blocked_speed while the law asks for more than
//     blocked_desired_min, for longer than blocked_timeout_s (blocked_people_timeout_s among people),
//   * the deviation |H* - H| exceeds deviation_max,
//   * the nominal time has reached the end of the plan but the goal is not reached, for end_timeout_s
//     (e.g. an avoidance manoeuvre left the car beside the path's end).
// After a trigger the monitor stays quiet for cooldown_s (a plan is being computed / handed over).
// Value type, no allocation, not thread-safe.
#include <cstdint>
#include <string_view>

namespace bisnav {

// kCrowdAhead is not the monitor's: the mission runner's crowd check (server/runtime/crowd_detour.hpp)
// asks for a detour round a crowd that fills the path ahead.
enum class ReplanReason : std::uint8_t { kNone, kFrozenTooLong, kBlocked, kDeviation, kEndNotReached, kCrowdAhead };
std::string_view replanReasonName(ReplanReason r);

struct ReplanOptions {
  double frozen_timeout_s = 8.0;
  double blocked_timeout_s = 5.0;
  // While pedestrians are around the car (ReplanInputs::people_near): people move, and a plan made from a
  // snapshot of a dense crowd cannot help (the lane is full; most such replans start in reverse, which the
  // runner's reverse gate then holds: students001 / aggressive, 8-14 "blocked" replans per run).
  double blocked_people_timeout_s = 15.0;
  double blocked_speed = 0.05;        // m/s
  double blocked_desired_min = 0.1;   // m/s
  double deviation_max = 3.0;         // m
  double end_timeout_s = 2.0;
  double cooldown_s = 3.0;
};

struct ReplanInputs {
  double frozen_for_s = 0.0;   // from the selector
  double applied_speed = 0.0;  // m/s after avoidance
  double desired_speed = 0.0;  // m/s from the law (before avoidance)
  double deviation = 0.0;      // m
  bool at_end_not_arrived = false;
  bool people_near = false;    // pedestrians tracked near the car now (blocked_people_timeout_s applies)
};

class ReplanMonitor {
 public:
  explicit ReplanMonitor(const ReplanOptions& o = {}) : opt_(o) {}
  void reset() { blocked_for_ = 0.0; end_for_ = 0.0; cooldown_ = 0.0; }
  ReplanReason update(const ReplanInputs& in, double dt);
  double blockedFor() const { return blocked_for_; }

 private:
  ReplanOptions opt_;
  double blocked_for_ = 0.0;
  double end_for_ = 0.0;
  double cooldown_ = 0.0;
};

}  // namespace bisnav
