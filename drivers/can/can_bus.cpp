#include "drivers/can/can_bus.hpp"

#include <fcntl.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <linux/can/raw.h>

namespace bisnav::can {

Result<CanBus> CanBus::openSocketCan(const std::string& ifname) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    return makeError(ErrorCode::kUnavailable, "CAN: socket(PF_CAN) failed: " + std::string(std::strerror(errno)),
                     "this kernel may lack CAN support (modprobe can can_raw)");
  }
  ifreq ifr{};
  if (ifname.size() >= sizeof(ifr.ifr_name)) {
    ::close(fd);
    return makeError(ErrorCode::kInvalidArgument, "CAN: interface name too long: " + ifname);
  }
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    return makeError(ErrorCode::kUnavailable, "CAN: no interface '" + ifname + "': " + err);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) < 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    return makeError(ErrorCode::kUnavailable, "CAN: bind to '" + ifname + "' failed: " + err);
  }
  return CanBus(fd);
}

CanBus CanBus::fromFd(int fd) {
  const int flags = ::fcntl(fd, F_GETFL, 0);
  ::fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  return CanBus(fd);
}

CanBus::CanBus(CanBus&& o) noexcept : fd_(o.fd_), bad_frames_(o.bad_frames_.load()), last_error_(std::move(o.last_error_)) {
  o.fd_ = -1;
}

CanBus& CanBus::operator=(CanBus&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    o.fd_ = -1;
    bad_frames_ = o.bad_frames_.load();
    last_error_ = std::move(o.last_error_);
  }
  return *this;
}

CanBus::~CanBus() {
  if (fd_ >= 0) ::close(fd_);
}

SendResult CanBus::trySend(const can_frame& frame) {
  const ssize_t n = ::send(fd_, &frame, sizeof(frame), MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof(frame))) return SendResult::kSent;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS)) return SendResult::kQueueFull;
  last_error_ = n < 0 ? std::strerror(errno) : "short write";
  return SendResult::kError;
}

std::optional<can_frame> CanBus::tryReceive() {
  while (true) {
    // One byte larger than a frame so that an oversized record is detected, not silently cut.
    unsigned char buf[sizeof(can_frame) + 1];
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), MSG_DONTWAIT);
    if (n < 0) return std::nullopt;  // EAGAIN (nothing pending) or an error
    if (n != static_cast<ssize_t>(sizeof(can_frame))) {
      ++bad_frames_;
      last_error_ = "record of " + std::to_string(n) + " bytes, expected " + std::to_string(sizeof(can_frame));
      continue;
    }
    can_frame f;
    std::memcpy(&f, buf, sizeof(f));
    if (f.can_dlc > CAN_MAX_DLEN) {
      ++bad_frames_;
      last_error_ = "DLC " + std::to_string(f.can_dlc) + " > 8";
      continue;
    }
    return f;
  }
}

}  // namespace bisnav::can
