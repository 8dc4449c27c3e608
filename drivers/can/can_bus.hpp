#pragma once
// CAN bus I/O on any file descriptor that carries `struct can_frame` records, one record per
// read()/write(): a PF_CAN/SOCK_RAW socket on the vehicle (openSocketCan), or in tests one end of a
// socketpair(AF_UNIX, SOCK_SEQPACKET) connected to a vehicle emulator (fromFd). The same code path
// runs in both cases; only the way the fd is obtained differs.
//
// Contract: every call is non-blocking. trySend() returns kSent, or kQueueFull when the kernel's
// transmit queue is full (EAGAIN/ENOBUFS): the frame is dropped, never queued in user space, and the
// caller treats it as a fault (stop). tryReceive() returns the next frame or nothing. A record whose
// size is not sizeof(can_frame) or whose DLC exceeds 8 is rejected and counted (badFrames()).
// Thread-safety: one thread sends, one thread receives; the counters are atomic.
#include <linux/can.h>

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "navigation/core/result.hpp"

namespace bisnav::can {

enum class SendResult { kSent, kQueueFull, kError };

class CanBus {
 public:
  static Result<CanBus> openSocketCan(const std::string& ifname);
  static CanBus fromFd(int fd);  // takes ownership, sets O_NONBLOCK

  CanBus(CanBus&& o) noexcept;
  CanBus& operator=(CanBus&& o) noexcept;
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;
  ~CanBus();

  SendResult trySend(const can_frame& frame);
  std::optional<can_frame> tryReceive();
  int fd() const { return fd_; }
  std::uint64_t badFrames() const { return bad_frames_.load(); }
  const std::string& lastError() const { return last_error_; }

 private:
  explicit CanBus(int fd) : fd_(fd) {}
  int fd_ = -1;
  std::atomic<std::uint64_t> bad_frames_{0};
  std::string last_error_;
};

}  // namespace bisnav::can
