#pragma once
// SICK laser over TCP (CoLa A on port 2111): a LaserPort fed by the driver's own thread.
// The thread connects, subscribes (sEN LMDscandata 1), frames and parses telegrams, stamps each scan
// with the Clock at reception and publishes it as an immutable snapshot. A broken or silent connection
// is closed and retried every reconnect_s; while it is down latestScan() keeps returning the last scan
// with its old stamp, so the runtime's freshness check stops the car. Malformed telegrams are counted
// (parseErrors(), lastError()) and skipped.
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "navigation/core/clock.hpp"
#include "navigation/core/ports.hpp"

namespace bisnav::laser {

struct SickLaserOptions {
  std::string host = "192.168.0.1";
  int port = 2111;
  double reconnect_s = 1.0;
  double silence_timeout_s = 1.0;  // no telegram for this long -> reconnect
  Pose2 vehicle_from_laser;
  float range_max = 50.0f;
};

class SickLaser final : public LaserPort {
 public:
  SickLaser(SickLaserOptions options, const Clock& clock);
  ~SickLaser() override;  // stops and joins the thread
  SickLaser(const SickLaser&) = delete;
  SickLaser& operator=(const SickLaser&) = delete;

  std::shared_ptr<const LaserScan> latestScan() const override;
  std::uint64_t scans() const { return scans_.load(); }
  std::uint64_t parseErrors() const { return parse_errors_.load(); }
  bool connected() const { return connected_.load(); }
  std::string lastError() const;

 private:
  void run();
  void serve(int fd);

  SickLaserOptions options_;
  const Clock& clock_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> connected_{false};
  std::atomic<std::uint64_t> scans_{0}, parse_errors_{0};
  mutable std::mutex mutex_;
  std::shared_ptr<const LaserScan> latest_;  // guarded by mutex_
  std::string last_error_;                   // guarded by mutex_
  std::thread thread_;
};

// In-process emulator for tests: listens on 127.0.0.1 (ephemeral port), waits for the subscription,
// then sends one telegram per period produced by `next` (raw bodies, so tests can inject garbage).
class SickEmulator {
 public:
  using Source = std::function<std::string(unsigned counter)>;
  SickEmulator(Source next, double period_s);
  ~SickEmulator();
  int port() const { return port_; }
  void dropClients();  // closes the current connection (the driver must reconnect)

 private:
  void run();
  Source next_;
  double period_s_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<bool> drop_{false};
  std::thread thread_;
};

}  // namespace bisnav::laser
