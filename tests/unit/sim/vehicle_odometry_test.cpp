// Actuator dynamics limits, odometry noise statistics against the configuration, and noise-free
// odometry integration against the true motion.
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/sim/odometry.hpp"
#include "drivers/sim/vehicle.hpp"
#include "navigation/kinematics/vehicle_model.hpp"
#include "tests/unit/test_vehicle.hpp"

namespace bisnav::sim {
namespace {

TEST(SimVehicle, SpeedAndSteeringRespectLimits) {
  const auto model = test::cycab();
  const auto& lim = model->params().limits;
  SimVehicle car(model, ActuatorConfig{0.0, 0.0, 0.0}, VehicleState{}, 1);
  double prev_v = 0.0, prev_phi = 0.0;
  for (int k = 0; k < 100; ++k) {
    car.step(Command{5.0, 1.0}, 0.05);  // beyond v_max and phi_max
    EXPECT_LE(car.state().v - prev_v, lim.a_max * 0.05 + 1e-9);
    EXPECT_LE(car.state().phi - prev_phi, lim.phi_rate_max * 0.05 + 1e-9);
    prev_v = car.state().v;
    prev_phi = car.state().phi;
  }
  EXPECT_NEAR(car.state().v, lim.v_max, 1e-9);
  EXPECT_NEAR(car.state().phi, lim.phi_max, 1e-9);
}

TEST(SimVehicle, SpeedLagIsFirstOrder) {
  const auto model = test::cycab();
  SimVehicle car(model, ActuatorConfig{0.5, 0.0, 0.0}, VehicleState{}, 1);
  // 0.2 m/s step: the acceleration limit (0.8 m/s^2) is not reached, so v(t) = 0.2 (1 - e^{-t/tau}).
  for (int k = 0; k < 10; ++k) car.step(Command{0.2, 0.0}, 0.05);
  EXPECT_NEAR(car.state().v, 0.2 * (1.0 - std::exp(-0.5 / 0.5)), 0.005);
}

TEST(SimOdometry, NoiseStatisticsMatchConfiguration) {
  const auto model = test::cycab();
  OdometryNoiseConfig cfg;
  cfg.wheel_speed_sigma = 0.03;
  cfg.scale_left = 1.02;
  cfg.scale_right = 0.99;
  cfg.steer_offset = 0.01;
  cfg.steer_sigma = 0.004;
  SimOdometry odo(model, cfg, 7);
  const double v = 1.0, phi = 0.0;  // straight: both wheels at v_R = v
  const int n = 20000;
  double sl = 0, sl2 = 0, sr = 0, sp = 0, sp2 = 0;
  for (int k = 0; k < n; ++k) {
    const auto& s = odo.measure(0.05 * k, v, phi);
    sl += s.v_rear_left;
    sl2 += s.v_rear_left * s.v_rear_left;
    sr += s.v_rear_right;
    sp += s.phi;
    sp2 += s.phi * s.phi;
  }
  const double ml = sl / n, mr = sr / n, mp = sp / n;
  EXPECT_NEAR(ml, 1.02, 0.002);
  EXPECT_NEAR(mr, 0.99, 0.002);
  EXPECT_NEAR(std::sqrt(sl2 / n - ml * ml), 0.03, 0.002);
  EXPECT_NEAR(mp, 0.01, 0.0002);
  EXPECT_NEAR(std::sqrt(sp2 / n - mp * mp), 0.004, 0.0003);
}

TEST(SimOdometry, WheelSpeedsFollowTheKinematics) {
  const auto model = test::cycab();
  double l, r;
  rearWheelSpeeds(*model, 1.0, 0.3, &l, &r);
  // Symmetric coupling: v_R = v_F, mean of the wheels = v_R; turning left -> left wheel slower.
  EXPECT_NEAR(0.5 * (l + r), 1.0, 1e-12);
  EXPECT_LT(l, r);
  // Difference = yaw rate * track (rear wheels steered by f: projected on the wheel direction).
  const double f = model->rearSteer(0.3);
  const double w = std::sin(0.3 - f) / (model->wheelbase() * std::cos(f));
  EXPECT_NEAR(r - l, w * model->params().track_width * std::cos(f), 1e-12);
}

TEST(SimOdometry, NoiseFreeIntegrationTracksTheTruth) {
  const auto model = test::cycab();
  OdometryNoiseConfig cfg{0.0, 1.0, 1.0, 0.0, 0.0};
  SimOdometry odo(model, cfg, 1);
  SimVehicle car(model, ActuatorConfig{0.0, 0.0, 0.0}, VehicleState{}, 1);
  odo.measure(0.0, 0.0, 0.0);
  for (int k = 1; k <= 600; ++k) {
    const double phi_cmd = 0.25 * std::sin(0.02 * k);
    car.step(Command{1.0, phi_cmd}, 0.05);
    odo.measure(0.05 * k, car.state().v, car.state().phi);
  }
  // The integrator holds the previous sample over each period (as a driver does): the error is
  // first order in the period, a few cm over 30 m.
  const Pose2 p = odo.pose().odom_from_vehicle;
  EXPECT_NEAR(p.x, car.state().x, 0.15);
  EXPECT_NEAR(p.y, car.state().y, 0.15);
  EXPECT_NEAR(angleDiff(p.theta, car.state().theta), 0.0, 0.02);
  EXPECT_GT(odo.pose().distance, 25.0);
}

TEST(SimOdometry, ReadsZeroAtStandstill) {
  const auto model = test::cycab();
  SimOdometry odo(model, OdometryNoiseConfig{0.05, 1.0, 1.0, 0.0, 0.01}, 3);
  for (int k = 0; k < 100; ++k) odo.measure(0.05 * k, 0.0, 0.1);
  EXPECT_EQ(odo.pose().odom_from_vehicle.x, 0.0);
  EXPECT_EQ(odo.last().vRear(), 0.0);
}

}  // namespace
}  // namespace bisnav::sim
