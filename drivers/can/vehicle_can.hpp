#pragma once
// The vehicle's CAN protocol and the VehiclePort on top of it (docs/can.md).
//
// Frames (little-endian, standard 11-bit ids):
//   0x100 COMMAND   DLC 8  int16 v_mm_s | int16 phi_1e4rad | uint8 seq | uint8 flags(bit0 enable) | uint8 0 | uint8 xor(0..6)
//   0x200 WHEELS    DLC 8  int16 v_rear_left_mm_s | int16 v_rear_right_mm_s | int16 phi_1e4rad | int16 phi_rear_1e4rad
//   0x201 STATUS    DLC 2  uint8 flags(bit0 estop, bit1 fault) | uint8 seq
// Every expected input is declared with its period and checked for freshness (opendbc's RxCheck):
// WHEELS every 20 ms, STATUS every 100 ms; feedback older than its limit is stale and latestFeedback()
// reports it through fresh(). A frame with a known id and the wrong DLC is rejected and counted, with
// the reason in lastRejection().
#include <linux/can.h>

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "drivers/can/can_bus.hpp"
#include "navigation/core/clock.hpp"
#include "navigation/core/ports.hpp"

namespace bisnav::can {

inline constexpr canid_t kCommandId = 0x100, kWheelsId = 0x200, kStatusId = 0x201;

struct Wheels {
  double v_rear_left = 0.0, v_rear_right = 0.0, phi = 0.0, phi_rear = 0.0;
};
struct DriveStatus {
  bool estop = false, fault = false;
  std::uint8_t seq = 0;
};

// Pure codec (no I/O). Encoding saturates to the wire range; decoding checks id and DLC.
can_frame encodeCommand(const Command& cmd, std::uint8_t seq, bool enable);
Result<Command> decodeCommand(const can_frame& f);  // for the emulator and tests
can_frame encodeWheels(const Wheels& w);
Result<Wheels> decodeWheels(const can_frame& f);
can_frame encodeStatus(const DriveStatus& s);
Result<DriveStatus> decodeStatus(const can_frame& f);

struct CanVehicleOptions {
  double wheels_timeout_s = 0.1;   // 5 periods of 20 ms
  double status_timeout_s = 0.5;   // 5 periods of 100 ms
  double v_abs_max = 8.0;          // m/s, hard limit applied before encoding
  double phi_abs_max = 0.6;        // rad
};

// VehiclePort over a CanBus. poll() drains received frames (call it from the driver's I/O thread or
// at the start of each control tick); send() encodes and transmits without blocking.
class CanVehicle final : public VehiclePort {
 public:
  CanVehicle(CanBus bus, const Clock& clock, CanVehicleOptions options = {});

  bool send(const Command& cmd, double stamp) override;
  std::optional<VehicleFeedback> latestFeedback() const override;

  int poll();                                // frames accepted
  bool fresh(double now) const;              // wheels and status both within their timeouts
  std::uint64_t rejectedFrames() const { return rejected_.load() + bus_.badFrames(); }
  std::uint64_t queueFullDrops() const { return queue_full_.load(); }
  std::string lastRejection() const;

 private:
  CanBus bus_;
  const Clock& clock_;
  CanVehicleOptions options_;
  std::uint8_t seq_ = 0;
  mutable std::mutex mutex_;
  VehicleFeedback feedback_;        // guarded by mutex_
  double wheels_stamp_ = -1e300;    // guarded by mutex_
  double status_stamp_ = -1e300;    // guarded by mutex_
  std::string last_rejection_;      // guarded by mutex_
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> queue_full_{0};
};

}  // namespace bisnav::can
