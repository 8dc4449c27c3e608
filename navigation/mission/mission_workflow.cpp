#include "navigation/mission/mission_workflow.hpp"

#include <array>
#include <initializer_list>
#include <type_traits>

namespace bisnav::mission {
namespace {

using S = MissionState;

constexpr std::array<std::pair<S, std::string_view>, 12> kStateNames{{
    {S::kIdle, "idle"},
    {S::kMapping, "mapping"},
    {S::kMapReady, "mapReady"},
    {S::kGoalSet, "goalSet"},
    {S::kPlanning, "planning"},
    {S::kPathProposed, "pathProposed"},
    {S::kValidated, "validated"},
    {S::kExecuting, "executing"},
    {S::kPaused, "paused"},
    {S::kReplanning, "replanning"},
    {S::kArrived, "arrived"},
    {S::kStopped, "stopped"},
}};

bool in(S s, std::initializer_list<S> set) {
  for (S x : set) {
    if (x == s) return true;
  }
  return false;
}

template <class... F>
struct Overload : F... {
  using F::operator()...;
};
template <class... F>
Overload(F...) -> Overload<F...>;

// The operator-facing events whose names allowedEvents() reports, one representative each.
const std::array<MissionEvent, 13>& operatorEvents() {
  static const std::array<MissionEvent, 13> k{
      ev::StartMapping{}, ev::SaveMap{}, ev::AbortMapping{}, ev::ActivateMap{}, ev::SetGoal{},
      ev::Accept{},       ev::SearchAgain{}, ev::Start{},     ev::Pause{},       ev::Resume{},
      ev::Stop{},         ev::Cancel{},   ev::DeactivateMap{}};
  return k;
}

}  // namespace

std::string_view stateName(MissionState s) {
  for (const auto& [state, name] : kStateNames) {
    if (state == s) return name;
  }
  return "idle";
}

std::optional<MissionState> stateFromName(std::string_view name) {
  for (const auto& [state, n] : kStateNames) {
    if (n == name) return state;
  }
  return std::nullopt;
}

std::string_view eventName(const MissionEvent& e) {
  return std::visit(Overload{
                        [](const ev::StartMapping&) { return std::string_view("startMapping"); },
                        [](const ev::SaveMap&) { return std::string_view("saveMap"); },
                        [](const ev::AbortMapping&) { return std::string_view("abortMapping"); },
                        [](const ev::ActivateMap&) { return std::string_view("activateMap"); },
                        [](const ev::DeactivateMap&) { return std::string_view("deactivateMap"); },
                        [](const ev::SetGoal&) { return std::string_view("setGoal"); },
                        [](const ev::PlanStarted&) { return std::string_view("planStarted"); },
                        [](const ev::PlanReady&) { return std::string_view("planReady"); },
                        [](const ev::PlanFailed&) { return std::string_view("planFailed"); },
                        [](const ev::Accept&) { return std::string_view("accept"); },
                        [](const ev::SearchAgain&) { return std::string_view("searchAgain"); },
                        [](const ev::Start&) { return std::string_view("start"); },
                        [](const ev::Pause&) { return std::string_view("pause"); },
                        [](const ev::Resume&) { return std::string_view("resume"); },
                        [](const ev::Replan&) { return std::string_view("replan"); },
                        [](const ev::ReplanReady&) { return std::string_view("replanReady"); },
                        [](const ev::Arrive&) { return std::string_view("arrive"); },
                        [](const ev::Stop&) { return std::string_view("stop"); },
                        [](const ev::Cancel&) { return std::string_view("cancel"); },
                    },
                    e);
}

bool MissionWorkflow::isMoving(MissionState s) {
  return in(s, {S::kMapping, S::kExecuting, S::kReplanning});
}

std::optional<MissionState> MissionWorkflow::target(const MissionEvent& e) const {
  const S s = snap_.state;
  const auto to = [s](std::initializer_list<S> from, S dest) -> std::optional<S> {
    if (in(s, from)) return dest;
    return std::nullopt;
  };
  return std::visit(
      Overload{
          [&](const ev::StartMapping&) { return to({S::kIdle, S::kMapReady}, S::kMapping); },
          [&](const ev::SaveMap&) { return to({S::kMapping}, S::kMapReady); },
          [&](const ev::AbortMapping&) {
            return to({S::kMapping}, snap_.map_id ? S::kMapReady : S::kIdle);
          },
          [&](const ev::ActivateMap&) {
            return to({S::kIdle, S::kMapReady, S::kArrived, S::kStopped}, S::kMapReady);
          },
          [&](const ev::DeactivateMap&) {
            return to({S::kIdle, S::kMapReady, S::kArrived, S::kStopped}, S::kIdle);
          },
          [&](const ev::SetGoal&) {
            return to({S::kMapReady, S::kGoalSet, S::kArrived, S::kStopped}, S::kGoalSet);
          },
          [&](const ev::PlanStarted&) { return to({S::kGoalSet}, S::kPlanning); },
          [&](const ev::PlanReady&) { return to({S::kPlanning}, S::kPathProposed); },
          [&](const ev::PlanFailed&) { return to({S::kPlanning}, S::kGoalSet); },
          [&](const ev::Accept&) { return to({S::kPathProposed}, S::kValidated); },
          [&](const ev::SearchAgain&) {
            return to({S::kPathProposed, S::kValidated, S::kGoalSet}, S::kPlanning);
          },
          [&](const ev::Start&) { return to({S::kValidated}, S::kExecuting); },
          [&](const ev::Pause&) { return to({S::kExecuting, S::kReplanning}, S::kPaused); },
          [&](const ev::Resume&) { return to({S::kPaused}, S::kExecuting); },
          [&](const ev::Replan&) { return to({S::kExecuting}, S::kReplanning); },
          [&](const ev::ReplanReady&) { return to({S::kReplanning}, S::kExecuting); },
          [&](const ev::Arrive&) { return to({S::kExecuting}, S::kArrived); },
          [&](const ev::Stop&) -> std::optional<S> {
            // Stop is always accepted: the car stops. Only a running mission changes state.
            if (in(s, {S::kExecuting, S::kPaused, S::kReplanning, S::kPlanning})) return S::kStopped;
            return s;
          },
          [&](const ev::Cancel&) {
            return to({S::kGoalSet, S::kPlanning, S::kPathProposed, S::kValidated, S::kExecuting,
                       S::kPaused, S::kReplanning, S::kArrived, S::kStopped},
                      S::kMapReady);
          },
      },
      e);
}

bool MissionWorkflow::allows(const MissionEvent& e) const { return target(e).has_value(); }

Result<MissionState> MissionWorkflow::apply(const MissionEvent& e, double stamp_s) {
  const std::optional<S> dest = target(e);
  if (!dest) {
    return makeError(ErrorCode::kConflict,
                     "cannot " + std::string(eventName(e)) + " in state " + std::string(stateName(snap_.state)),
                     "state=" + std::string(stateName(snap_.state)));
  }
  if (std::holds_alternative<ev::Stop>(e) && *dest == snap_.state) return snap_.state;  // no-op stop

  MissionSnapshot next = snap_;
  next.state = *dest;
  next.since = stamp_s;
  next.reason.clear();
  ++next.revision;
  std::visit(Overload{
                 [&](const ev::SaveMap& m) { next.map_id = m.map_id; },
                 [&](const ev::ActivateMap& m) {
                   next.map_id = m.map_id;
                   next.goal.reset();
                   next.path_id.reset();
                 },
                 [&](const ev::DeactivateMap&) {
                   next.map_id.reset();
                   next.goal.reset();
                   next.path_id.reset();
                 },
                 [&](const ev::StartMapping&) {
                   next.goal.reset();
                   next.path_id.reset();
                 },
                 [&](const ev::SetGoal& g) {
                   next.goal = g.goal;
                   next.path_id.reset();
                 },
                 [&](const ev::PlanReady& p) { next.path_id = p.path_id; },
                 [&](const ev::ReplanReady& p) { next.path_id = p.path_id; },
                 [&](const ev::PlanFailed& f) {
                   next.reason = f.reason;
                   next.path_id.reset();
                 },
                 [&](const ev::Replan& r) { next.reason = r.reason; },
                 [&](const ev::Stop& st) { next.reason = st.reason; },
                 [&](const ev::Cancel&) {
                   next.goal.reset();
                   next.path_id.reset();
                 },
                 [](const auto&) {},
             },
             e);
  snap_ = std::move(next);
  return snap_.state;
}

std::vector<std::string_view> MissionWorkflow::allowedEvents() const {
  std::vector<std::string_view> out;
  for (const MissionEvent& e : operatorEvents()) {
    if (!allows(e)) continue;
    if (std::holds_alternative<ev::Stop>(e) && !in(snap_.state, {S::kExecuting, S::kPaused, S::kReplanning,
                                                                  S::kPlanning, S::kMapping})) {
      continue;  // stop is always accepted, but only offered where something moves
    }
    out.push_back(eventName(e));
  }
  return out;
}

}  // namespace bisnav::mission
