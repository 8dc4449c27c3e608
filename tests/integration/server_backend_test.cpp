// bisnavd with the hardware backends (config backend: {vehicle: can, laser: sick}), through the
// production code path: the CAN side is one end of a socketpair(AF_UNIX, SOCK_SEQPACKET) carrying
// struct can_frame records (this kernel has no AF_CAN; bisnavd gets the other end as an inherited
// fd, `can: {fd: N}`), played here by a drive emulator thread (WHEELS every 20 ms, STATUS every
// 100 ms, wheel speeds following the COMMAND frames); the laser is drivers/laser's SickEmulator
// (CoLa A over TCP on 127.0.0.1). Checks: teleop reaches the CAN port; stale CAN feedback and a
// silent laser each stop the car (COMMAND v = 0) within their timeouts, with the reason in /state;
// and --check-config rejects bad backend blocks with errors naming the key.
#include <sys/socket.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <vector>

#include "drivers/can/vehicle_can.hpp"
#include "drivers/laser/sick_laser.hpp"
#include "drivers/laser/sick_telegram.hpp"
#include "tests/integration/server_harness.hpp"

namespace bisnav::test {
namespace {

using Clock = std::chrono::steady_clock;

// The drive electronics on the other end of the socketpair.
class DriveEmulator {
 public:
  explicit DriveEmulator(int fd) : fd_(fd), thread_([this] { run(); }) {}
  ~DriveEmulator() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  void setFeeding(bool on) { feeding_ = on; }
  struct Cmd {
    Clock::time_point t;
    double v, phi;
    bool enable;
  };
  std::vector<Cmd> commands() {
    std::lock_guard lk(mu_);
    return cmds_;
  }
  // The first command at or after t0 with |v| < 1e-9 (time since t0, s), or -1.
  double firstStopAfter(Clock::time_point t0) {
    std::lock_guard lk(mu_);
    for (const auto& c : cmds_)
      if (c.t >= t0 && std::abs(c.v) < 1e-9) return std::chrono::duration<double>(c.t - t0).count();
    return -1.0;
  }
  double lastV() {
    std::lock_guard lk(mu_);
    return cmds_.empty() ? 0.0 : cmds_.back().v;
  }

 private:
  void run() {
    auto next_wheels = Clock::now(), next_status = Clock::now();
    double v = 0.0, phi = 0.0;
    std::uint8_t seq = 0;
    while (!stop_) {
      can_frame f{};
      while (::recv(fd_, &f, sizeof f, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof f)) {
        if (auto c = can::decodeCommand(f)) {
          const bool enable = (f.data[5] & 1) != 0;
          std::lock_guard lk(mu_);
          cmds_.push_back({Clock::now(), c->v, c->phi, enable});
          v = c->v, phi = c->phi;  // an ideal drive: the wheels follow the command
        }
      }
      const auto now = Clock::now();
      if (feeding_ && now >= next_wheels) {
        const can_frame w = can::encodeWheels(can::Wheels{v, v, phi, 0.0});
        (void)::send(fd_, &w, sizeof w, MSG_DONTWAIT);
        next_wheels = now + std::chrono::milliseconds(20);
      }
      if (feeding_ && now >= next_status) {
        const can_frame s = can::encodeStatus(can::DriveStatus{false, false, seq++});
        (void)::send(fd_, &s, sizeof s, MSG_DONTWAIT);
        next_status = now + std::chrono::milliseconds(100);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  int fd_;
  std::atomic<bool> stop_{false}, feeding_{true};
  std::mutex mu_;
  std::vector<Cmd> cmds_;
  std::thread thread_;
};

LaserScan openScan() {
  LaserScan s;
  s.angle_min = -1.5707963267948966;
  s.angle_increment = 0.5 * 3.141592653589793 / 180.0;
  for (int i = 0; i < 361; ++i) s.ranges.push_back(20.0f);  // open space
  return s;
}

std::string backendYaml(int can_fd, int sick_port) {
  const std::string root = BISNAV_SOURCE_DIR;
  return "  backend:\n    vehicle: can\n    laser: sick\n    scenario: " + root +
         "/config/scenarios/carpark_mapping_drive.yaml\n    can: {fd: " + std::to_string(can_fd) +
         "}\n    sick: {host: 127.0.0.1, port: " + std::to_string(sick_port) + ", scan_timeout_s: 0.5}\n";
}

template <class Pred>
bool waitUntil(Pred pred, double timeout_s) {
  const auto until = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

TEST(ServerBackend, CanAndSickDriveAndStaleInputsStopTheCar) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  const LaserScan scan = openScan();
  auto sick = std::make_unique<laser::SickEmulator>([&](unsigned c) { return laser::formatScanTelegram(scan, c); }, 0.04);
  DriveEmulator drive(sv[0]);
  Server server;
  server.start(ServerOptions{backendYaml(sv[1], sick->port()), ""});
  ::close(sv[1]);  // bisnavd holds its own copy
  const std::string token = makeToken(server, "operator");
  ASSERT_FALSE(token.empty());
  const auto state = [&] { return server.request(bhttp::verb::get, "/api/v1/state", {}, {{"Authorization", "Bearer " + token}}).json(); };
  // Inputs fresh: no stale error once the first scan and feedback arrived.
  ASSERT_TRUE(waitUntil([&] { return state()["errors"].empty(); }, 5.0)) << state().dump();
  WsConn ws;
  ASSERT_TRUE(ws.connect(server.port(), token));
  // Teleop at 20 Hz from a thread (the dead-man needs a message every < 200 ms).
  std::atomic<bool> teleop{true};
  std::thread joystick([&] {
    while (teleop) {
      ws.send(Json{{"type", "teleop"}, {"v", 0.5}, {"phi", 0.1}});
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  // The command reaches the CAN port.
  EXPECT_TRUE(waitUntil([&] { return std::abs(drive.lastV() - 0.5) < 0.01; }, 3.0)) << "last v " << drive.lastV();
  EXPECT_TRUE(waitUntil([&] { return state()["velocity"]["vx"].get<double>() > 0.3; }, 2.0)) << "speed from the WHEELS frames";
  Json s = state();
  EXPECT_EQ(s["controlLaw"]["mode"], "manual") << s.dump();

  // 1. The drive goes silent: stale CAN feedback (WHEELS limit 100 ms) -> stop command.
  const auto t_can = Clock::now();
  drive.setFeeding(false);
  ASSERT_TRUE(waitUntil([&] { return drive.firstStopAfter(t_can) >= 0.0; }, 2.0));
  const double can_stop = drive.firstStopAfter(t_can);
  std::printf("BACKEND: CAN feedback silent -> stop command after %.0f ms\n", can_stop * 1000.0);
  EXPECT_LE(can_stop, 0.1 + 0.1 + 0.1) << "WHEELS timeout + 2 ticks + scheduling of bisnavd and this emulator";
  s = state();
  EXPECT_EQ(s["controlLaw"]["mode"], "stop") << s.dump();
  EXPECT_NE(s["controlLaw"]["reason"].get<std::string>().find("no CAN feedback"), std::string::npos) << s.dump();
  ASSERT_FALSE(s["errors"].empty());
  EXPECT_EQ(s["errors"][0]["errorType"], "staleInput");
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(drive.lastV(), 0.0) << "the stop holds while the feedback is stale, teleop or not";

  // 2. Feedback back: teleop drives again.
  drive.setFeeding(true);
  EXPECT_TRUE(waitUntil([&] { return std::abs(drive.lastV() - 0.5) < 0.01; }, 3.0)) << "last v " << drive.lastV();

  // 3. The laser goes silent (emulator gone): stale scans (limit 0.5 s) -> stop command.
  const auto t_laser = Clock::now();
  sick.reset();
  ASSERT_TRUE(waitUntil([&] { return drive.firstStopAfter(t_laser) >= 0.0; }, 3.0));
  const double laser_stop = drive.firstStopAfter(t_laser);
  std::printf("BACKEND: laser silent -> stop command after %.0f ms\n", laser_stop * 1000.0);
  EXPECT_LE(laser_stop, 0.5 + 0.04 + 0.1 + 0.1) << "scan timeout + scan period + 2 ticks + scheduling";
  s = state();
  EXPECT_NE(s["controlLaw"]["reason"].get<std::string>().find("laser"), std::string::npos) << s.dump();
  teleop = false;
  joystick.join();
  const std::string m = server.request(bhttp::verb::get, "/metrics").body;
  EXPECT_NE(m.find("bisnav_laser_scans_total"), std::string::npos);
  EXPECT_NE(m.find("bisnav_can_rejected_frames_total 0"), std::string::npos) << m;
  server.stop();
}

// --check-config: runs bisnavd on a config and returns (exit code, stderr+stdout).
std::pair<int, std::string> checkConfig(const std::string& backend_yaml) {
  const auto dir = std::filesystem::temp_directory_path() / ("bisnavd-cc-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string cfg = (dir / "bisnavd.yaml").string();
  std::ofstream(cfg) << "bisnavd:\n  auth: {users_file: " << (dir / "users.json").string() << "}\n"
                     << backend_yaml << "  maps: {directory: " << (dir / "maps").string() << "}\n";
  const std::string out = (dir / "out.txt").string();
  const int rc = std::system((std::string(BISNAVD_BIN) + " --config " + cfg + " --check-config >" + out + " 2>&1").c_str());
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove_all(dir);
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, text};
}

TEST(ServerBackend, CheckConfigNamesWhatIsWrongWithTheBackend) {
  const std::string sc = std::string("    scenario: ") + BISNAV_SOURCE_DIR + "/config/scenarios/carpark_mapping_drive.yaml\n";
  auto ok = checkConfig("  backend:\n    vehicle: sim\n    laser: sim\n" + sc);
  EXPECT_EQ(ok.first, 0) << ok.second;
  auto r = checkConfig("  backend:\n    vehicle: can\n    laser: sim\n" + sc);
  EXPECT_EQ(r.first, 1) << r.second;
  EXPECT_NE(r.second.find("bisnavd.backend.laser"), std::string::npos) << r.second;
  r = checkConfig("  backend:\n    vehicle: tram\n" + sc);
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("bisnavd.backend.vehicle"), std::string::npos) << r.second;
  EXPECT_NE(r.second.find("can"), std::string::npos) << r.second;
  r = checkConfig("  backend:\n    vehicle: can\n    laser: sick\n" + sc + "    can: {fd: 977}\n    sick: {host: 127.0.0.1}\n");
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("backend.can.fd 977 is not an open file descriptor"), std::string::npos) << r.second;
  r = checkConfig("  backend:\n    vehicle: can\n    laser: sick\n" + sc + "    can: {interface: can0}\n    sick: {host: 127.0.0.1}\n");
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("backend.can"), std::string::npos) << r.second;  // no AF_CAN on this kernel / no can0
  r = checkConfig("  backend:\n    vehicle: sim\n    laser: sick\n" + sc);
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("bisnavd.backend.sick"), std::string::npos) << r.second;
  r = checkConfig("  backend:\n    vehicle: sim\n    laser: sick\n" + sc + "    sick: {host: 127.0.0.1, port: 70000}\n");
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("bisnavd.backend.sick.port"), std::string::npos) << r.second;
  r = checkConfig("  backend:\n    type: sim\n    vehicle: sim\n" + sc);
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("either the legacy type"), std::string::npos) << r.second;
  r = checkConfig("  backend:\n    vehicle: can\n    laser: sick\n" + sc + "    can: {fd: 3, interface: can0}\n    sick: {host: h}\n");
  EXPECT_EQ(r.first, 1);
  EXPECT_NE(r.second.find("not both"), std::string::npos) << r.second;
}

}  // namespace
}  // namespace bisnav::test
