// Pedestrian governor (forward / reverse speed cap so the car can stop before a tracked pedestrian can
// reach its leading face) and the blind-zone guard's negative evidence (forgetSeenFree).
#include "navigation/avoidance/pedestrian_governor.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/test_scans.hpp"

namespace bisnav {
namespace {

using test::scanWithDisc;

constexpr double kFront = 1.55, kRear = -0.35, kHalf = 0.6;

// A pedestrian at p0 walking at w, tracked for 1 s (map = vehicle frame at the origin, t = 0..1 s).
struct Walker {
  MovingObstacleTracker tracker;
  BlindZoneGuard guard{BlindZoneOptions{}, kRear, kHalf};
  Walker(const Vec2& p0, const Vec2& w) {
    for (int k = 0; k <= 10; ++k) {
      const double t = 0.1 * k;
      tracker.update(scanWithDisc(p0 + w * t, t), Pose2{});
      guard.observe(tracker, t);
    }
  }
};

TEST(PedestrianGovernor, StandingPedestrianAheadCapsSoTheCarStopsBeforeHim) {
  Walker s(Vec2(5.0, 0.0), Vec2::Zero());
  ASSERT_EQ(s.guard.remembered(), 1);
  const PedestrianGovernor g(PedestrianGovernorOptions{}, kFront, kRear, kHalf);
  const GovernorResult r = g.limit(1.5, s.guard, Pose2{}, 1.0);
  EXPECT_TRUE(r.limited);
  EXPECT_GT(r.v, 0.3);
  EXPECT_LT(r.v, 1.5);
  // The capped stop ends before the pedestrian's disc (model radius + margin + 0.5 accel T^2).
  const PedestrianGovernorOptions& o = g.options();
  const double big_t = o.lag_s + r.v / o.decel;
  const double ahead = s.tracker.track(0).position.x() - kFront;
  EXPECT_LE(g.stoppingDistance(r.v), ahead - o.radius - o.margin - 0.5 * o.accel * big_t * big_t + 1e-3);
  // Reverse is not limited by someone ahead of the car.
  EXPECT_FALSE(g.limit(-0.8, s.guard, Pose2{}, 1.0).limited);
  // Close in front: stop.
  EXPECT_EQ(g.limit(1.0, s.guard, Pose2{3.0, 0.0, 0.0}, 1.0).v, 0.0);
}

TEST(PedestrianGovernor, FittedToAVehicleThatBrakesLessOrLagsMore) {
  // The CyCab (a_max 0.8 m/s^2, speed servo 0.3 s) keeps the defaults; a vehicle that can only brake at
  // 0.4 m/s^2, or whose servo lags 0.7 s, gets the longer envelope and a lower cap for the same pedestrian.
  const PedestrianGovernorOptions d;
  const PedestrianGovernorOptions cycab = governorFittedTo(d, 0.8, 0.3);
  EXPECT_EQ(cycab.decel, d.decel);
  EXPECT_EQ(cycab.lag_s, d.lag_s);
  const PedestrianGovernorOptions weak = governorFittedTo(d, 0.4, 0.3);
  EXPECT_EQ(weak.decel, 0.4);
  const PedestrianGovernorOptions slow = governorFittedTo(d, 1.5, 0.7);
  EXPECT_EQ(slow.decel, d.decel) << "more braking than the defaults assume is not relied on";
  EXPECT_NEAR(slow.lag_s, 0.7 + d.sensing_lag_s, 1e-12);
  EXPECT_EQ(governorFittedTo(d, 0.8, 0.0).lag_s, d.lag_s) << "no servo model (CAN): the default dead time";
  Walker s(Vec2(5.0, 0.0), Vec2::Zero());
  const double v_cycab = PedestrianGovernor(cycab, kFront, kRear, kHalf).limit(1.5, s.guard, Pose2{}, 1.0).v;
  for (const auto& o : {weak, slow}) {
    const PedestrianGovernor g(o, kFront, kRear, kHalf);
    const double v = g.limit(1.5, s.guard, Pose2{}, 1.0).v;
    EXPECT_LT(v, v_cycab - 0.05);
    const double big_t = o.lag_s + v / o.decel;
    EXPECT_LE(g.stoppingDistance(v), 5.0 - kFront - o.radius - o.margin - 0.5 * o.accel * big_t * big_t + 0.05);
  }
}

TEST(PedestrianGovernor, CrossingPedestrianSlowsTheCarButNotOneWalkingAway) {
  const PedestrianGovernor g(PedestrianGovernorOptions{}, kFront, kRear, kHalf);
  // 2 m ahead of the front bumper and 2 m to the left, crossing towards the car's path at 1.3 m/s.
  Walker crossing(Vec2(kFront + 2.0, 2.0 + 1.3), Vec2(0.0, -1.3));
  ASSERT_EQ(crossing.guard.remembered(), 1);
  const GovernorResult r = g.limit(1.4, crossing.guard, Pose2{}, 1.0);
  EXPECT_TRUE(r.limited);
  EXPECT_LT(r.v, 1.0);
  // The same pedestrian walking away from the path is no constraint.
  Walker away(Vec2(kFront + 2.0, 2.0 - 1.3), Vec2(0.0, 1.3));
  EXPECT_FALSE(g.limit(1.4, away.guard, Pose2{}, 1.0).limited);
}

TEST(PedestrianGovernor, BesideTheCarAndOldSightingsDoNotLimitForward) {
  const PedestrianGovernor g(PedestrianGovernorOptions{}, kFront, kRear, kHalf);
  // Standing 1.6 m to the left of the car's middle: a car driving straight cannot close on him.
  Walker side(Vec2(0.6, 1.6), Vec2::Zero());
  ASSERT_EQ(side.guard.remembered(), 1);
  EXPECT_FALSE(g.limit(1.0, side.guard, Pose2{}, 1.0).limited);
  // A sighting 5 m ahead but 3 s old: forward ignores it (the front laser would see him), reverse
  // towards it (car turned around) is capped.
  Walker old(Vec2(5.0, 0.0), Vec2::Zero());
  EXPECT_FALSE(g.limit(1.0, old.guard, Pose2{}, 4.0).limited);
  const GovernorResult rev = g.limit(-1.0, old.guard, Pose2{2.5, 0.0, M_PI}, 4.0);
  EXPECT_TRUE(rev.limited);
  EXPECT_GT(rev.v, -1.0);
  PedestrianGovernorOptions off;
  off.enabled = false;
  EXPECT_EQ(PedestrianGovernor(off, kFront, kRear, kHalf).limit(1.0, old.guard, Pose2{4.0, 0.0, 0.0}, 1.0).v, 1.0);
}

TEST(BlindZoneGuard, ForgetsASightingWhoseDiscWasSeenEmpty) {
  // Seen walking towards the car, then the pedestrian is gone (a replay ends) in full view.
  Walker s(Vec2(6.0, 0.5), Vec2(-1.0, 0.0));
  ASSERT_EQ(s.guard.remembered(), 1);
  const LaserScan empty = scanWithDisc(Vec2(NAN, NAN), 1.2);
  s.guard.forgetSeenFree(empty, Pose2{}, Pose2{}, 1.2);
  EXPECT_EQ(s.guard.remembered(), 0);
  // Occluded: a return in front of the predicted disc keeps it.
  Walker o(Vec2(6.0, 0.5), Vec2(-1.0, 0.0));
  o.guard.forgetSeenFree(scanWithDisc(Vec2(2.0, 0.45), 1.2), Pose2{}, Pose2{}, 1.2);
  EXPECT_EQ(o.guard.remembered(), 1);
  // Out of the field (the car turned away): kept.
  Walker b(Vec2(6.0, 0.5), Vec2(-1.0, 0.0));
  b.guard.forgetSeenFree(empty, Pose2{0.0, 0.0, M_PI}, Pose2{}, 1.2);
  EXPECT_EQ(b.guard.remembered(), 1);
}

TEST(PedestrianGovernor, ATurningCarsSideThatSwingsTowardsAPedestrianBesideItIsCapped) {
  // A pedestrian standing 0.35 m beside the right rear of the car (R frame (-0.2, -0.95)): driving
  // straight, or turning right (the rear swings left, away from him), the side does not close on him;
  // turning left at full lock the bi-steered rear swings right at 0.46 v towards him, so the speed is
  // capped to keep that below side_closing_max (the at-fault rule's 0.05 m/s, with margin).
  Walker s(Vec2(0.8, -0.95), Vec2::Zero());
  ASSERT_EQ(s.guard.remembered(), 1);
  const PedestrianGovernor g(PedestrianGovernorOptions{}, kFront, kRear, kHalf);
  const Pose2 car{1.0, 0.0, 0.0};
  const GovernorTurn left{1.0 / std::hypot(0.6, 1.64), 0.6}, right{-1.0 / std::hypot(0.6, 1.64), 0.6};
  EXPECT_FALSE(g.limit(1.0, s.guard, car, 1.0).limited);
  EXPECT_FALSE(g.limit(1.0, s.guard, car, 1.0, right, right).limited);
  const GovernorResult r = g.limit(1.0, s.guard, car, 1.0, left, GovernorTurn{});
  EXPECT_TRUE(r.limited);
  const double closing_per_v = left.kappa * (0.6 - (-0.2));  // lateral speed of the side at x = -0.2 per m/s
  EXPECT_LE(r.v * closing_per_v, g.options().side_closing_max + 1e-3);
  // Either turn counts (measured vs commanded steering).
  EXPECT_TRUE(g.limit(1.0, s.guard, car, 1.0, right, left).limited);
  // Session 8: seen last 5 s ago (he stood there, out of the laser's view, while the car stood still:
  // students001 seed 1, t = 100.5 s, the rear swung into him at 0.11 m/s). The sides still count him
  // (the former rule dropped sightings older than the 2 s prediction horizon); past side_max_age_s not.
  const double later = 1.0 + 5.0;
  ASSERT_GT(later - 1.0, g.options().horizon_s);
  const GovernorResult old_sighting = g.limit(1.0, s.guard, car, later, left, GovernorTurn{});
  EXPECT_TRUE(old_sighting.limited);
  EXPECT_LE(old_sighting.v * closing_per_v, g.options().side_closing_max + 1e-3);
  EXPECT_FALSE(g.limit(1.0, s.guard, car, 1.0 + g.options().side_max_age_s + 0.5, left, GovernorTurn{}).limited);
  EXPECT_FALSE(g.limit(1.0, s.guard, car, later).limited) << "straight: an old sighting beside the car does not limit";
}

TEST(PedestrianGovernor, ThePartOfTheSideWithinAPedestriansReachCountsNotOnlyThePointLevelWithHim) {
  // A pedestrian standing 0.35 m beside the left side level with the ICR (R frame (0.6, 0.95); the
  // symmetric bi-steered car turns about x = L/2 = 0.6): the side there does not move sideways, but the
  // front corner within his reach swings towards him when the car turns left (aggressive seed 3,
  // t = 140 s: contact at the front-left corner, closing 0.15 m/s; the former rule read 0 at his x).
  Walker s(Vec2(1.6, 0.95), Vec2::Zero());
  ASSERT_EQ(s.guard.remembered(), 1);
  const PedestrianGovernor g(PedestrianGovernorOptions{}, kFront, kRear, kHalf);
  const Pose2 car{1.0, 0.0, 0.0};
  const GovernorTurn left{1.0 / std::hypot(0.6, 1.64), 0.6};
  EXPECT_FALSE(g.limit(1.0, s.guard, car, 1.0).limited);  // straight: the sides do not move
  const GovernorResult r = g.limit(1.0, s.guard, car, 1.0, left, GovernorTurn{});
  ASSERT_TRUE(r.limited);
  // Within his reach (radius + margin = 0.4 m, growing with the prediction time) the side's fastest point
  // is at least 0.4 m ahead of the ICR: the car is slowed to well under 1 m/s (0.31 m/s here).
  EXPECT_LT(r.v, 0.5);
  EXPECT_GE(r.v, 0.0);
  // Beyond the footprint's front he does not reach the side at all: far ahead of the ICR stays free.
  Walker far(Vec2(1.6, 2.5), Vec2::Zero());
  EXPECT_FALSE(g.limit(1.0, far.guard, car, 1.0, left, GovernorTurn{}).limited);
}

}  // namespace
}  // namespace bisnav
