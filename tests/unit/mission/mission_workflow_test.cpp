#include "navigation/mission/mission_workflow.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace bisnav::mission {
namespace {

using S = MissionState;

MissionWorkflow toValidated() {
  MissionWorkflow w;
  EXPECT_TRUE(w.apply(ev::StartMapping{}, 1.0).ok());
  EXPECT_TRUE(w.apply(ev::SaveMap{"carpark"}, 2.0).ok());
  EXPECT_TRUE(w.apply(ev::SetGoal{Pose2{10, 2, 0.5}}, 3.0).ok());
  EXPECT_TRUE(w.apply(ev::PlanStarted{}, 3.0).ok());
  EXPECT_TRUE(w.apply(ev::PlanReady{"p-1"}, 4.0).ok());
  EXPECT_TRUE(w.apply(ev::Accept{}, 5.0).ok());
  return w;
}

TEST(MissionWorkflow, HappyPathRecordsMapGoalAndPath) {
  MissionWorkflow w = toValidated();
  EXPECT_EQ(w.state(), S::kValidated);
  ASSERT_TRUE(w.apply(ev::Start{}, 6.0).ok());
  ASSERT_TRUE(w.apply(ev::Arrive{}, 20.0).ok());
  const auto& s = w.snapshot();
  EXPECT_EQ(s.state, S::kArrived);
  EXPECT_EQ(s.map_id.value_or(""), "carpark");
  ASSERT_TRUE(s.goal.has_value());
  EXPECT_DOUBLE_EQ(s.goal->x, 10.0);
  EXPECT_EQ(s.path_id.value_or(""), "p-1");
  EXPECT_DOUBLE_EQ(s.since, 20.0);
  EXPECT_EQ(s.revision, 8u);
}

TEST(MissionWorkflow, InvalidTransitionIsConflictAndChangesNothing) {
  MissionWorkflow w;
  const MissionSnapshot before = w.snapshot();
  auto r = w.apply(ev::Start{}, 9.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kConflict);
  EXPECT_EQ(r.error().details, "state=idle");
  EXPECT_NE(r.error().message.find("start"), std::string::npos);
  EXPECT_EQ(w.snapshot().revision, before.revision);
  EXPECT_EQ(w.snapshot().since, before.since);
  EXPECT_EQ(w.state(), S::kIdle);

  MissionWorkflow v = toValidated();
  const auto rev = v.snapshot().revision;
  EXPECT_FALSE(v.apply(ev::Accept{}, 7.0).ok());  // already validated
  EXPECT_FALSE(v.apply(ev::StartMapping{}, 7.0).ok());
  EXPECT_EQ(v.snapshot().revision, rev);
  EXPECT_EQ(v.snapshot().path_id.value_or(""), "p-1");
}

TEST(MissionWorkflow, PlanFailedReturnsToGoalSetWithReason) {
  MissionWorkflow w;
  ASSERT_TRUE(w.apply(ev::ActivateMap{"m"}, 0).ok());
  ASSERT_TRUE(w.apply(ev::SetGoal{Pose2{}}, 0).ok());
  ASSERT_TRUE(w.apply(ev::PlanStarted{}, 0).ok());
  ASSERT_TRUE(w.apply(ev::PlanFailed{"goal in collision"}, 1).ok());
  EXPECT_EQ(w.state(), S::kGoalSet);
  EXPECT_EQ(w.snapshot().reason, "goal in collision");
  ASSERT_TRUE(w.apply(ev::SearchAgain{}, 2).ok());
  EXPECT_EQ(w.state(), S::kPlanning);
}

TEST(MissionWorkflow, StopFromMovingStatesAndNoOpElsewhere) {
  for (int variant = 0; variant < 3; ++variant) {
    MissionWorkflow w = toValidated();
    ASSERT_TRUE(w.apply(ev::Start{}, 6).ok());
    if (variant == 1) {
      ASSERT_TRUE(w.apply(ev::Pause{}, 7).ok());
    }
    if (variant == 2) {
      ASSERT_TRUE(w.apply(ev::Replan{"blocked"}, 7).ok());
    }
    ASSERT_TRUE(w.apply(ev::Stop{"operator"}, 8).ok());
    EXPECT_EQ(w.state(), S::kStopped);
    EXPECT_EQ(w.snapshot().reason, "operator");
    ASSERT_TRUE(w.apply(ev::Cancel{}, 9).ok());
    EXPECT_EQ(w.state(), S::kMapReady);
    EXPECT_FALSE(w.snapshot().goal.has_value());
  }
  MissionWorkflow m;
  ASSERT_TRUE(m.apply(ev::StartMapping{}, 0).ok());
  const auto rev = m.snapshot().revision;
  ASSERT_TRUE(m.apply(ev::Stop{"operator"}, 1).ok());
  EXPECT_EQ(m.state(), S::kMapping);
  EXPECT_EQ(m.snapshot().revision, rev);
}

TEST(MissionWorkflow, PauseResumeAndReplan) {
  MissionWorkflow w = toValidated();
  ASSERT_TRUE(w.apply(ev::Start{}, 6).ok());
  EXPECT_FALSE(w.apply(ev::Resume{}, 6).ok());
  ASSERT_TRUE(w.apply(ev::Pause{}, 7).ok());
  EXPECT_FALSE(w.apply(ev::Arrive{}, 7).ok());
  ASSERT_TRUE(w.apply(ev::Resume{}, 8).ok());
  ASSERT_TRUE(w.apply(ev::Replan{"path blocked"}, 9).ok());
  ASSERT_TRUE(w.apply(ev::ReplanReady{"p-2"}, 10).ok());
  EXPECT_EQ(w.state(), S::kExecuting);
  EXPECT_EQ(w.snapshot().path_id.value_or(""), "p-2");
}

TEST(MissionWorkflow, AbortMappingKeepsPreviousMap) {
  MissionWorkflow fresh;
  ASSERT_TRUE(fresh.apply(ev::StartMapping{}, 0).ok());
  ASSERT_TRUE(fresh.apply(ev::AbortMapping{}, 1).ok());
  EXPECT_EQ(fresh.state(), S::kIdle);
  MissionWorkflow w;
  ASSERT_TRUE(w.apply(ev::ActivateMap{"a"}, 0).ok());
  ASSERT_TRUE(w.apply(ev::StartMapping{}, 1).ok());
  ASSERT_TRUE(w.apply(ev::AbortMapping{}, 2).ok());
  EXPECT_EQ(w.state(), S::kMapReady);
  EXPECT_EQ(w.snapshot().map_id.value_or(""), "a");
}

TEST(MissionWorkflow, AllowedEventsMatchAllows) {
  MissionWorkflow w = toValidated();
  const auto names = w.allowedEvents();
  EXPECT_EQ(std::count(names.begin(), names.end(), "start"), 1);
  EXPECT_EQ(std::count(names.begin(), names.end(), "accept"), 0);
  EXPECT_EQ(std::count(names.begin(), names.end(), "cancel"), 1);
  EXPECT_EQ(std::count(names.begin(), names.end(), "searchAgain"), 1);
}

TEST(MissionWorkflow, StateNamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(S::kStopped); ++i) {
    const auto s = static_cast<S>(i);
    EXPECT_EQ(stateFromName(stateName(s)), s);
  }
  EXPECT_FALSE(stateFromName("bogus").has_value());
}

}  // namespace
}  // namespace bisnav::mission
