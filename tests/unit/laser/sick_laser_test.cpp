// SICK CoLa A telegrams and the TCP driver against the in-process emulator on 127.0.0.1.
#include "drivers/laser/sick_laser.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "drivers/laser/sick_telegram.hpp"
#include "navigation/core/angle.hpp"

namespace bisnav::laser {
namespace {

LaserScan sampleScan() {
  LaserScan s;
  s.angle_min = -kPi / 2;
  s.angle_increment = rad(0.5);
  s.scan_time = 0.14;
  for (int i = 0; i < 361; ++i) {
    s.ranges.push_back(1.0f + 0.01f * static_cast<float>(i));
    s.intensities.push_back(i % 50 == 0 ? 1.0f : 0.2f);
  }
  s.ranges[10] = std::numeric_limits<float>::quiet_NaN();  // no return
  return s;
}

// A telegram as an LMS1xx prints it (DIST1 only, scale 1.0, start -45 deg = -450000, step 0.5 deg).
constexpr const char* kRealShape =
    "sRA LMDscandata 1 1 89A27F 0 0 343 347 28A8F5A 28A9863 0 0 0 0 0 1388 168 0 1 DIST1 3F800000 00000000 "
    "FFF92230 1388 5 2F4 2F5 0 2F7 2F8 0 0 0 0 0 0";

TEST(SickTelegram, ParsesTheRealLayout) {
  auto s = parseScanTelegram(kRealShape);
  ASSERT_TRUE(s.ok()) << s.error().toString();
  ASSERT_EQ(s->size(), 5u);
  EXPECT_NEAR(deg(s->angle_min), -45.0 - 90.0, 1e-9);
  EXPECT_NEAR(deg(s->angle_increment), 0.5, 1e-9);
  EXPECT_NEAR(s->ranges[0], 0.756f, 1e-6);
  EXPECT_TRUE(std::isnan(s->ranges[2]));  // 0 mm = no echo
  EXPECT_TRUE(s->intensities.empty());
}

TEST(SickTelegram, FormatParseRoundTrip) {
  const LaserScan in = sampleScan();
  auto out = parseScanTelegram(formatScanTelegram(in, 42));
  ASSERT_TRUE(out.ok()) << out.error().toString();
  ASSERT_EQ(out->size(), in.size());
  EXPECT_NEAR(out->angle_min, in.angle_min, 1e-6);
  EXPECT_NEAR(out->angle_increment, in.angle_increment, 1e-7);
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (std::isnan(in.ranges[i])) {
      EXPECT_TRUE(std::isnan(out->ranges[i]));
    } else {
      EXPECT_NEAR(out->ranges[i], in.ranges[i], 0.0006f);
    }
    EXPECT_NEAR(out->intensities[i], in.intensities[i], 0.003f);
  }
  EXPECT_NEAR(out->scan_time, 0.14, 1e-3);
}

TEST(SickTelegram, BadInputNamesTheField) {
  const std::string good = formatScanTelegram(sampleScan(), 1);
  for (std::size_t cut : {5ul, 40ul, 120ul, good.size() / 2}) {
    auto r = parseScanTelegram(good.substr(0, cut));
    ASSERT_FALSE(r.ok()) << "accepted a telegram cut at " << cut;
    EXPECT_NE(r.error().message.find("SICK telegram"), std::string::npos);
  }
  auto garbage = parseScanTelegram("sRA LMDscandata 1 1 ZZZ");
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.error().message.find("serial number"), std::string::npos) << garbage.error().message;
  EXPECT_FALSE(parseScanTelegram("sRN SomethingElse 1").ok());
  EXPECT_FALSE(parseScanTelegram("").ok());
}

TEST(SickTelegram, FramerSplitsStreamAndBoundsGarbage) {
  TelegramFramer f(100);
  std::vector<std::string> out;
  f.feed("junk\x02" "abc\x03\x02" "de", out);
  f.feed("f\x03zz", out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], "abc");
  EXPECT_EQ(out[1], "def");
  out.clear();
  f.feed("\x02" + std::string(500, 'x'), out);  // no ETX: dropped at the bound
  f.feed("\x02ok\x03", out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], "ok");
  EXPECT_EQ(f.dropped(), 1u);
}

bool waitFor(const std::function<bool()>& cond, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return cond();
}

TEST(SickLaser, ReceivesScansFromEmulatorSkipsGarbageAndReconnects) {
  const LaserScan scan = sampleScan();
  SickEmulator emu([&](unsigned c) { return c % 4 == 3 ? std::string("sSN LMDscandata 1 1 nonsense") : formatScanTelegram(scan, c); },
                   0.02);
  SteadyClock clock;
  SickLaserOptions opt;
  opt.host = "127.0.0.1";
  opt.port = emu.port();
  opt.reconnect_s = 0.1;
  opt.vehicle_from_laser = Pose2{1.55, 0.0, 0.0};
  SickLaser laser(opt, clock);
  ASSERT_TRUE(waitFor([&] { return laser.scans() >= 5; }, 10.0)) << laser.lastError();
  auto s = laser.latestScan();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->size(), 361u);
  EXPECT_NEAR(s->vehicle_from_laser.x, 1.55, 1e-12);
  EXPECT_NEAR(s->ranges[100], 2.0f, 0.001f);
  ASSERT_TRUE(waitFor([&] { return laser.parseErrors() >= 1; }, 5.0));
  // The link drops: the driver reconnects by itself and scans flow again.
  const auto before = laser.scans();
  emu.dropClients();
  ASSERT_TRUE(waitFor([&] { return laser.scans() >= before + 5; }, 10.0)) << laser.lastError();
}

TEST(SickLaser, NoLaserMeansNoScanAndAClearError) {
  SteadyClock clock;
  SickLaserOptions opt;
  opt.host = "127.0.0.1";
  opt.port = 1;  // nothing listens there
  opt.reconnect_s = 0.05;
  SickLaser laser(opt, clock);
  ASSERT_TRUE(waitFor([&] { return !laser.lastError().empty(); }, 5.0));
  EXPECT_EQ(laser.latestScan(), nullptr);
  EXPECT_NE(laser.lastError().find("connect"), std::string::npos);
}

}  // namespace
}  // namespace bisnav::laser
