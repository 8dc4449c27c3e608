// The CAN driver over socketpair(AF_UNIX, SOCK_SEQPACKET): the same record-per-read I/O path as a
// PF_CAN raw socket (this kernel has no AF_CAN/vcan). The other end plays the vehicle's drive.
#include "drivers/can/vehicle_can.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>

namespace bisnav::can {
namespace {

struct Pair {
  int ours = -1, theirs = -1;
  Pair() {
    int fds[2];
    EXPECT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds), 0);
    ours = fds[0];
    theirs = fds[1];
  }
  ~Pair() { ::close(theirs); }
  void emit(const can_frame& f) const { ASSERT_EQ(::write(theirs, &f, sizeof(f)), static_cast<ssize_t>(sizeof(f))); }
  can_frame take() const {
    can_frame f{};
    EXPECT_EQ(::read(theirs, &f, sizeof(f)), static_cast<ssize_t>(sizeof(f)));
    return f;
  }
};

TEST(VehicleCan, CodecRoundTrips) {
  const can_frame c = encodeCommand(Command{1.234, -0.2}, 7, true);
  auto d = decodeCommand(c);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d->v, 1.234, 1e-3);
  EXPECT_NEAR(d->phi, -0.2, 1e-4);
  auto w = decodeWheels(encodeWheels(Wheels{0.5, -0.25, 0.1, -0.1}));
  ASSERT_TRUE(w.ok());
  EXPECT_NEAR(w->v_rear_right, -0.25, 1e-3);
  EXPECT_NEAR(w->phi_rear, -0.1, 1e-4);
  // Saturation instead of wrap-around.
  EXPECT_NEAR(decodeCommand(encodeCommand(Command{1e6, 0}, 0, true))->v, 32.767, 1e-9);
}

TEST(VehicleCan, CorruptCommandRejected) {
  can_frame c = encodeCommand(Command{1.0, 0.1}, 1, true);
  c.data[0] ^= 0x10;
  auto d = decodeCommand(c);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("checksum"), std::string::npos);
}

TEST(VehicleCan, FeedbackOverSocketPair) {
  Pair p;
  ManualClock clock(10.0);
  CanVehicle vehicle(CanBus::fromFd(p.ours), clock);
  EXPECT_FALSE(vehicle.latestFeedback().has_value());
  EXPECT_FALSE(vehicle.fresh(clock.now()));
  p.emit(encodeWheels(Wheels{1.0, 1.2, 0.05, -0.05}));
  p.emit(encodeStatus(DriveStatus{false, false, 1}));
  EXPECT_EQ(vehicle.poll(), 2);
  auto fb = vehicle.latestFeedback();
  ASSERT_TRUE(fb.has_value());
  EXPECT_NEAR(fb->odometry.vRear(), 1.1, 1e-3);
  EXPECT_NEAR(fb->odometry.phi, 0.05, 1e-4);
  EXPECT_DOUBLE_EQ(fb->stamp, 10.0);
  EXPECT_TRUE(vehicle.fresh(10.05));
  // Stale feedback: 0.2 s without WHEELS is beyond the 0.1 s limit.
  EXPECT_FALSE(vehicle.fresh(10.2));
  p.emit(encodeStatus(DriveStatus{true, false, 2}));
  vehicle.poll();
  EXPECT_TRUE(vehicle.latestFeedback()->estop);
}

TEST(VehicleCan, WrongLengthFramesRejectedAndCounted) {
  Pair p;
  ManualClock clock;
  CanVehicle vehicle(CanBus::fromFd(p.ours), clock);
  can_frame short_wheels = encodeWheels(Wheels{1, 1, 0, 0});
  short_wheels.can_dlc = 6;
  p.emit(short_wheels);
  EXPECT_EQ(vehicle.poll(), 0);
  EXPECT_EQ(vehicle.rejectedFrames(), 1u);
  EXPECT_NE(vehicle.lastRejection().find("DLC 6, expected 8"), std::string::npos) << vehicle.lastRejection();
  EXPECT_FALSE(vehicle.latestFeedback().has_value());
  // A record that is not a can_frame at all (wrong size on the wire).
  const char junk[5] = {1, 2, 3, 4, 5};
  ASSERT_EQ(::write(p.theirs, junk, sizeof(junk)), 5);
  can_frame too_long = encodeStatus(DriveStatus{});
  too_long.can_dlc = 9;
  p.emit(too_long);
  p.emit(encodeWheels(Wheels{0.3, 0.3, 0, 0}));  // a good frame after the bad ones still gets through
  EXPECT_EQ(vehicle.poll(), 1);
  EXPECT_EQ(vehicle.rejectedFrames(), 3u);
  EXPECT_NEAR(vehicle.latestFeedback()->odometry.vRear(), 0.3, 1e-3);
}

TEST(VehicleCan, CommandsReachTheBusAndNonFiniteMeansStop) {
  Pair p;
  ManualClock clock;
  CanVehicle vehicle(CanBus::fromFd(p.ours), clock);
  ASSERT_TRUE(vehicle.send(Command{0.8, 0.1}, 0.0));
  auto c = decodeCommand(p.take());
  ASSERT_TRUE(c.ok());
  EXPECT_NEAR(c->v, 0.8, 1e-3);
  ASSERT_TRUE(vehicle.send(Command{std::nan(""), 0.1}, 0.0));
  c = decodeCommand(p.take());
  ASSERT_TRUE(c.ok());
  EXPECT_DOUBLE_EQ(c->v, 0.0);
  // Hard limits applied before the wire.
  ASSERT_TRUE(vehicle.send(Command{50.0, 2.0}, 0.0));
  c = decodeCommand(p.take());
  EXPECT_NEAR(c->v, 8.0, 1e-3);
  EXPECT_NEAR(c->phi, 0.6, 1e-4);
}

TEST(VehicleCan, FullQueueDropsNeverBlocks) {
  Pair p;
  int small = 4096;
  ::setsockopt(p.ours, SOL_SOCKET, SO_SNDBUF, &small, sizeof(small));
  ManualClock clock;
  CanVehicle vehicle(CanBus::fromFd(p.ours), clock);
  int sent = 0;
  bool dropped = false;
  for (int i = 0; i < 100000 && !dropped; ++i) {  // the peer never reads
    if (vehicle.send(Command{0.5, 0.0}, 0.0)) {
      ++sent;
    } else {
      dropped = true;
    }
  }
  EXPECT_TRUE(dropped);
  EXPECT_GT(sent, 0);
  EXPECT_EQ(vehicle.queueFullDrops(), 1u);
}

TEST(VehicleCan, SocketCanUnavailableIsAClearError) {
  auto bus = CanBus::openSocketCan("can0");
  if (bus.ok()) GTEST_SKIP() << "this machine has a real can0; the error path is not reachable";
  EXPECT_NE(bus.error().message.find("CAN"), std::string::npos);
}

}  // namespace
}  // namespace bisnav::can
