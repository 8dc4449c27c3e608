// OdometryHistory (server/runtime/odometry_history.hpp): the ring buffer that moves scan landmarks
// from the scan stamp to the tick, shared by the mapping driver, the SLAM localiser and the SLAM
// worker; and the odometry integrator's turn transient (navigation/slam/odometry_prediction.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "navigation/slam/odometry_prediction.hpp"
#include "server/runtime/odometry_history.hpp"

namespace bisnav {
namespace {

TEST(OdometryHistory, EmptyHasNoPose) {
  OdometryHistory h;
  EXPECT_TRUE(h.empty());
  EXPECT_FALSE(h.at(1.0).has_value());
  EXPECT_FALSE(h.newest().has_value());
}

TEST(OdometryHistory, InterpolatesBetweenTicksAndClampsOutside) {
  OdometryHistory h;
  ASSERT_TRUE(h.push(1.0, Pose2{0, 0, 0}));
  ASSERT_TRUE(h.push(1.1, Pose2{0.1, 0, 0.02}));
  ASSERT_TRUE(h.push(1.2, Pose2{0.2, 0.002, 0.04}));
  const Pose2 mid = *h.at(1.05);
  EXPECT_NEAR(mid.x, 0.05, 1e-9);
  EXPECT_NEAR(mid.theta, 0.01, 1e-9);
  const Pose2 q = *h.at(1.175);  // 3/4 of the second increment
  const Pose2 rel = Pose2{0.1, 0, 0.02}.inverse() * Pose2{0.2, 0.002, 0.04};
  const Pose2 expect = Pose2{0.1, 0, 0.02} * Pose2{0.75 * rel.x, 0.75 * rel.y, 0.75 * rel.theta};
  EXPECT_NEAR(q.x, expect.x, 1e-12);
  EXPECT_NEAR(q.y, expect.y, 1e-12);
  EXPECT_NEAR(q.theta, expect.theta, 1e-12);
  EXPECT_DOUBLE_EQ(h.at(0.5)->x, 0.0);   // older than the window: the oldest sample
  EXPECT_DOUBLE_EQ(h.at(9.0)->x, 0.2);   // newer than the newest: the newest sample
  EXPECT_DOUBLE_EQ(h.at(1.1)->x, 0.1);   // exactly on a sample
}

TEST(OdometryHistory, RingKeepsTheNewestSamplesAndRestartsWhenTimeGoesBack) {
  OdometryHistory h;
  const std::size_t n = OdometryHistory::kCapacity + 10;
  for (std::size_t k = 0; k < n; ++k) ASSERT_TRUE(h.push(0.05 * static_cast<double>(k), Pose2{static_cast<double>(k), 0, 0}));
  EXPECT_EQ(h.size(), OdometryHistory::kCapacity);
  EXPECT_DOUBLE_EQ(h.at(0.0)->x, 10.0);  // the 10 oldest were overwritten
  EXPECT_DOUBLE_EQ(h.newest()->x, static_cast<double>(n - 1));
  EXPECT_NEAR(h.at(0.05 * 40.5)->x, 40.5, 1e-9);
  EXPECT_FALSE(h.push(0.0, Pose2{7, 0, 0}));  // time went backwards: the history restarts
  EXPECT_EQ(h.size(), 1u);
  EXPECT_DOUBLE_EQ(h.at(3.0)->x, 7.0);
  h.clear();
  EXPECT_TRUE(h.empty());
}

// Entering and leaving a turn: the steering moves between two samples. The integrator must not
// lag the steering by a sample period (a zero-order hold of the earlier sample gave ~0.8 deg of
// heading error per turn at 1 m/s and 20 Hz, which made the GPF diverge on the car-park drive).
TEST(OdometryIntegrator, TurnEntryAndExitHaveNoSamplePeriodLag) {
  const double L = 1.2, v = 1.0, dt = 0.05, tau = 0.1, phi_max = 0.3;
  OdometryIntegrator odo(L, nullptr);  // symmetric rear steer
  auto phiTarget = [&](double t) { return (t > 1.0 && t < 4.0) ? phi_max : 0.0; };
  // Truth: first-order steering lag, fine integration.
  double th_true = 0.0, phi = 0.0, t = 0.0;
  double th_odo = 0.0, worst = 0.0;
  const double h = 1e-4;
  OdometrySample s;
  s.stamp = 0.0;
  s.v_rear_left = s.v_rear_right = v;  // constant speed at R
  s.phi = 0.0;
  odo.add(s);
  for (int k = 1; k <= 120; ++k) {
    const double t_end = k * dt;
    while (t < t_end - 1e-12) {
      phi += (phiTarget(t) - phi) * h / tau;
      th_true += v * std::sin(2.0 * phi) / (L * std::cos(phi)) * h;
      t += h;
    }
    s.stamp = t_end;
    s.phi = phi;
    odo.add(s);
    th_odo += odo.take().theta;
    worst = std::max(worst, std::abs(th_odo - th_true));
  }
  EXPECT_GT(th_true, 1.0);       // a real turn (> 57 deg)
  EXPECT_LT(worst, rad(0.1));    // was 0.77 deg with the zero-order hold
}

}  // namespace
}  // namespace bisnav
