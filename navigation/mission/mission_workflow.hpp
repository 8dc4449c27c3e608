#pragma once
// The operator workflow (architecture.md "The operator workflow"): one state machine shared by the
// UI and the REST API. Every transition is a typed event; apply() either performs the transition
// and returns the new state, or returns a kConflict error naming the current state and changes
// nothing (not even the reason or the timestamps).
//
//   idle -> mapping (manual drive) -> mapReady -> goalSet -> planning -> pathProposed
//        -> (validated | planning again) -> executing <-> paused / replanning
//        -> arrived | stopped;  cancel -> mapReady from any mission state.
//
// Pure: no clock; the caller passes the time stamp (s, any monotonic axis) with each event.
// Thread-safety: none (the owner serialises access, e.g. under its own mutex).
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"

namespace bisnav::mission {

enum class MissionState {
  kIdle,
  kMapping,
  kMapReady,
  kGoalSet,
  kPlanning,
  kPathProposed,
  kValidated,
  kExecuting,
  kPaused,
  kReplanning,
  kArrived,
  kStopped,
};

// The typed events. Data-carrying events hold what the transition records.
namespace ev {
struct StartMapping {};
struct SaveMap { std::string map_id; };
struct AbortMapping {};
struct ActivateMap { std::string map_id; };
struct DeactivateMap {};  // the active map was deleted
struct SetGoal { Pose2 goal; };
struct PlanStarted {};    // goalSet -> planning (the planner job was queued)
struct PlanReady { std::string path_id; };
struct PlanFailed { std::string reason; };
struct Accept {};
struct SearchAgain {};
struct Start {};
struct Pause {};
struct Resume {};
struct Replan { std::string reason; };
struct ReplanReady { std::string path_id; };
struct Arrive {};
struct Stop { std::string reason; };
struct Cancel {};
}  // namespace ev

using MissionEvent =
    std::variant<ev::StartMapping, ev::SaveMap, ev::AbortMapping, ev::ActivateMap, ev::DeactivateMap,
                 ev::SetGoal, ev::PlanStarted, ev::PlanReady, ev::PlanFailed, ev::Accept, ev::SearchAgain,
                 ev::Start, ev::Pause, ev::Resume, ev::Replan, ev::ReplanReady, ev::Arrive, ev::Stop,
                 ev::Cancel>;

// Wire names (camelCase), e.g. "pathProposed", "searchAgain".
std::string_view stateName(MissionState s);
std::string_view eventName(const MissionEvent& e);
std::optional<MissionState> stateFromName(std::string_view name);

// What the workflow knows about the current mission.
struct MissionSnapshot {
  MissionState state = MissionState::kIdle;
  double since = 0.0;              // s, stamp of the last transition
  std::string reason;              // why the last transition happened (planner message, stop reason)
  std::optional<std::string> map_id;
  std::optional<Pose2> goal;
  std::optional<std::string> path_id;
  std::uint64_t revision = 0;      // +1 per transition
};

class MissionWorkflow {
 public:
  MissionWorkflow() = default;

  const MissionSnapshot& snapshot() const { return snap_; }
  MissionState state() const { return snap_.state; }

  // Performs the transition or returns kConflict ("cannot <event> in state <state>",
  // details "state=<state>") and leaves everything unchanged.
  Result<MissionState> apply(const MissionEvent& e, double stamp_s);

  // Whether e is valid now (same rule as apply, without side effects).
  bool allows(const MissionEvent& e) const;

  // Names of the operator events valid in the current state (for the UI's buttons).
  std::vector<std::string_view> allowedEvents() const;

  // True in states where the car may move under automatic control.
  static bool isMoving(MissionState s);

 private:
  std::optional<MissionState> target(const MissionEvent& e) const;

  MissionSnapshot snap_;
};

}  // namespace bisnav::mission
