// The CAN + SICK control backend (server/runtime/control_backend.hpp) over a socketpair and the
// SICK emulator: odometry from WHEELS, the COMMAND frames, and the staleness rules.
#include "server/runtime/control_backend.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "drivers/can/vehicle_can.hpp"
#include "drivers/laser/sick_laser.hpp"
#include "drivers/laser/sick_telegram.hpp"
#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {
namespace {

LaserScan scan() {
  LaserScan s;
  s.angle_min = -1.0;
  s.angle_increment = 0.01;
  s.ranges.assign(201, 10.0f);
  return s;
}

struct Fixture {
  int sv[2] = {-1, -1};
  ServerConfig cfg;
  ScenarioConfig sc;
  std::shared_ptr<const VehicleModel> model;
  ManualClock clock;
  std::unique_ptr<laser::SickEmulator> sick;
  LaserScan telegram_scan = scan();

  Fixture() {
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
    auto s = loadScenarioFile("config/scenarios/carpark_mapping_drive.yaml");
    EXPECT_TRUE(s.ok()) << s.error().toString();
    sc = *s;
    model = *VehicleModel::create(sc.vehicle);
    sick = std::make_unique<laser::SickEmulator>([this](unsigned c) { return laser::formatScanTelegram(telegram_scan, c); }, 0.03);
    cfg.vehicle = "can", cfg.laser = "sick", cfg.can_fd = sv[1], cfg.sick_host = "127.0.0.1", cfg.sick_port = sick->port();
  }
  ~Fixture() { ::close(sv[0]); }
  void feed(double v, double phi, std::uint8_t seq) {
    const can_frame w = can::encodeWheels(can::Wheels{v, v, phi, 0.0});
    const can_frame st = can::encodeStatus(can::DriveStatus{false, false, seq});
    ASSERT_EQ(::send(sv[0], &w, sizeof w, 0), static_cast<ssize_t>(sizeof w));
    ASSERT_EQ(::send(sv[0], &st, sizeof st, 0), static_cast<ssize_t>(sizeof st));
  }
};

TEST(ControlBackend, CanOdometryCommandsAndStaleness) {
  Fixture fx;
  auto b = makeControlBackend(fx.cfg, fx.sc, fx.model, nullptr, fx.clock);
  ASSERT_TRUE(b.ok()) << b.error().toString();
  ControlBackend& be = **b;
  EXPECT_EQ(be.name(), "can+sick");
  be.sense();
  EXPECT_NE(be.staleReason().find("no CAN feedback"), std::string::npos) << be.staleReason();
  // 1 m/s straight for ~0.6 s, WHEELS every 20 ms, one sense() per 20 ms.
  bool laser_seen = false;
  double t_first = -1.0, t_last = 0.0;  // backend time of the first / last sense() (= WHEELS stamps)
  for (int i = 0; i < 30; ++i) {
    fx.feed(1.0, 0.0, static_cast<std::uint8_t>(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    be.sense();
    if (t_first < 0.0) t_first = be.time();
    t_last = be.time();
    laser_seen = laser_seen || be.newScan() != nullptr;
  }
  EXPECT_TRUE(laser_seen);
  EXPECT_EQ(be.staleReason(), "");
  EXPECT_NEAR(be.speed(), 1.0, 1e-3);
  // 1 m/s held between the WHEELS stamps: x = elapsed time (the frames are stamped at reception).
  const double x = be.odometryPose().odom_from_vehicle.x;
  EXPECT_NEAR(x, t_last - t_first, 0.03) << "elapsed " << t_last - t_first;
  EXPECT_GT(x, 0.4);
  EXPECT_NEAR(be.odometryPose().odom_from_vehicle.y, 0.0, 1e-9);
  // A command goes out as a COMMAND frame.
  ASSERT_TRUE(be.act(Command{0.4, 0.05}, 0.05));
  can_frame f{};
  ssize_t n = 0;
  do n = ::recv(fx.sv[0], &f, sizeof f, 0);
  while (n == static_cast<ssize_t>(sizeof f) && (f.can_id & CAN_SFF_MASK) != can::kCommandId);
  auto c = can::decodeCommand(f);
  ASSERT_TRUE(c.ok()) << c.error().toString();
  EXPECT_NEAR(c->v, 0.4, 1e-3);
  EXPECT_NEAR(c->phi, 0.05, 1e-3);
  // Silence on the bus: stale after the WHEELS timeout (0.1 s).
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  be.sense();
  EXPECT_NE(be.staleReason().find("no CAN feedback for"), std::string::npos) << be.staleReason();
  // Feedback again, but the laser goes silent: stale after scan_timeout_s.
  fx.sick.reset();
  for (int i = 0; i < 40; ++i) {
    fx.feed(0.0, 0.0, static_cast<std::uint8_t>(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    be.sense();
  }
  EXPECT_NE(be.staleReason().find("no laser scan for"), std::string::npos) << be.staleReason();
}

// backend.sick_rear: a second emulated scanner. Its scans come out as the rear scans, stamped with its
// mount; its metrics are named apart; once it falls silent the inputs are stale and the message says which
// laser (the front one keeps scanning).
TEST(ControlBackend, ARearSickScannerFeedsTheRearScansAndItsSilenceIsStale) {
  Fixture fx;
  auto rear = std::make_unique<laser::SickEmulator>([&fx](unsigned c) { return laser::formatScanTelegram(fx.telegram_scan, c); }, 0.03);
  fx.cfg.sick_rear = true;
  fx.cfg.sick_rear_host = "127.0.0.1";
  fx.cfg.sick_rear_port = rear->port();
  fx.cfg.sick_rear_mount_x = -0.35;
  fx.cfg.sick_rear_mount_yaw = M_PI;
  auto b = makeControlBackend(fx.cfg, fx.sc, fx.model, nullptr, fx.clock);
  ASSERT_TRUE(b.ok()) << b.error().toString();
  ControlBackend& be = **b;
  int rear_scans = 0;
  for (int i = 0; i < 30; ++i) {
    fx.feed(0.0, 0.0, static_cast<std::uint8_t>(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    be.sense();
    if (const auto r = be.newRearScan()) {
      ++rear_scans;
      EXPECT_NEAR(r->vehicle_from_laser.x, -0.35, 1e-12);
      EXPECT_NEAR(r->vehicle_from_laser.theta, M_PI, 1e-12);
    }
  }
  EXPECT_GT(rear_scans, 5);
  EXPECT_EQ(be.staleReason(), "");
  std::ostringstream m;
  be.metrics(m);
  EXPECT_NE(m.str().find("bisnav_rear_laser_scans_total "), std::string::npos) << m.str();
  EXPECT_NE(m.str().find("bisnav_laser_scans_total "), std::string::npos) << m.str();
  rear.reset();
  int front_scans = 0;
  for (int i = 0; i < 40; ++i) {
    fx.feed(0.0, 0.0, static_cast<std::uint8_t>(i));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    be.sense();
    if (i >= 20 && be.newScan()) ++front_scans;
  }
  EXPECT_NE(be.staleReason().find("no rear laser scan for"), std::string::npos) << be.staleReason();
  EXPECT_GT(front_scans, 5);  // not the front scanner: it is still delivering
}

TEST(ControlBackend, EStopFromTheDriveIsAStaleInput) {
  Fixture fx;
  auto b = makeControlBackend(fx.cfg, fx.sc, fx.model, nullptr, fx.clock);
  ASSERT_TRUE(b.ok());
  const can_frame w = can::encodeWheels(can::Wheels{});
  const can_frame st = can::encodeStatus(can::DriveStatus{true, false, 1});
  ASSERT_GT(::send(fx.sv[0], &w, sizeof w, 0), 0);
  ASSERT_GT(::send(fx.sv[0], &st, sizeof st, 0), 0);
  (*b)->sense();
  EXPECT_EQ((*b)->staleReason(), "drive reports the emergency stop");
}

TEST(ControlBackend, ConfigurationErrors) {
  Fixture fx;
  ServerConfig c = fx.cfg;
  c.laser = "sim";
  auto r = makeControlBackend(c, fx.sc, fx.model, nullptr, fx.clock);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("laser: sim needs backend.vehicle: sim"), std::string::npos);
  c = fx.cfg;
  c.can_fd = 999;
  r = makeControlBackend(c, fx.sc, fx.model, nullptr, fx.clock);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("fd 999 is not an open file descriptor"), std::string::npos);
  c = fx.cfg;
  c.can_fd = -1;
  c.can_interface = "can0";
  r = makeControlBackend(c, fx.sc, fx.model, nullptr, fx.clock);
  ASSERT_FALSE(r.ok());  // this kernel has no AF_CAN (and no can0)
  EXPECT_EQ(r.error().message.rfind("backend.can: ", 0), 0u) << r.error().message;
}

TEST(ControlBackend, TheSimBackendHandsOnTheScenariosSecondLaser) {
  auto sc = loadScenarioFile("config/scenarios/carpark_mapping_drive.yaml");
  ASSERT_TRUE(sc.ok()) << sc.error().toString();
  auto model = *VehicleModel::create(sc->vehicle);
  auto world = sim::World::create(sc->world);
  ASSERT_TRUE(world.ok());
  ServerConfig cfg;
  cfg.vehicle = "sim", cfg.laser = "sim";
  ManualClock clock;
  for (const bool rear_laser : {false, true}) {
    ScenarioConfig s = *sc;
    if (rear_laser) s.sim.rear_laser = sim::rearBumperLaser(-0.35);
    auto b = makeControlBackend(cfg, s, model, *world, clock);
    ASSERT_TRUE(b.ok()) << b.error().toString();
    int front = 0, rear = 0;
    for (int n = 0; n < 40; ++n) {  // 2 s
      (*b)->act(Command::stop(0.0), 0.05);
      (*b)->sense();
      if ((*b)->newScan()) ++front;
      if (const auto r = (*b)->newRearScan()) {
        ++rear;
        EXPECT_EQ(r->size(), 271u);
        EXPECT_NEAR(r->vehicle_from_laser.theta, M_PI, 1e-12);
      }
    }
    EXPECT_NEAR(front, 14, 1);  // the front laser's 0.14 s either way
    if (rear_laser) EXPECT_NEAR(rear, 20, 1);  // every 0.1 s
    else EXPECT_EQ(rear, 0);
  }
}

}  // namespace
}  // namespace bisnav
