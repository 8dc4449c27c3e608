#include "drivers/laser/sick_laser.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <vector>

#include "drivers/laser/sick_telegram.hpp"

namespace bisnav::laser {
namespace {

void sleepFor(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

bool sendAll(int fd, const std::string& data) {
  std::size_t off = 0;
  while (off < data.size()) {
    const ssize_t n = ::send(fd, data.data() + off, data.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return false;
    off += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

SickLaser::SickLaser(SickLaserOptions options, const Clock& clock) : options_(std::move(options)), clock_(clock) {
  thread_ = std::thread([this] { run(); });
}

SickLaser::~SickLaser() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

std::shared_ptr<const LaserScan> SickLaser::latestScan() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::string SickLaser::lastError() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

void SickLaser::run() {
  while (!stop_) {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(options_.port));
    const bool addr_ok = ::inet_pton(AF_INET, options_.host.c_str(), &addr.sin_addr) == 1;
    if (fd >= 0 && addr_ok && ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
      int one = 1;
      ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
      serve(fd);
    } else {
      std::lock_guard<std::mutex> lock(mutex_);
      last_error_ = addr_ok ? "connect to " + options_.host + ":" + std::to_string(options_.port) + " failed: " + std::strerror(errno)
                            : "bad laser address '" + options_.host + "'";
    }
    if (fd >= 0) ::close(fd);
    connected_ = false;
    for (double waited = 0.0; waited < options_.reconnect_s && !stop_; waited += 0.05) sleepFor(0.05);
  }
}

void SickLaser::serve(int fd) {
  const std::string subscribe = std::string(1, kStx) + "sEN LMDscandata 1" + std::string(1, kEtx);
  if (!sendAll(fd, subscribe)) return;
  connected_ = true;
  TelegramFramer framer;
  std::vector<std::string> bodies;
  char buf[16384];
  double last_rx = clock_.now();
  while (!stop_) {
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, 50);
    if (r < 0) return;
    if (r == 0) {
      if (clock_.now() - last_rx > options_.silence_timeout_s) {
        std::lock_guard<std::mutex> lock(mutex_);
        last_error_ = "laser silent for more than " + std::to_string(options_.silence_timeout_s) + " s";
        return;
      }
      continue;
    }
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      last_error_ = n == 0 ? "laser closed the connection" : std::string("recv: ") + std::strerror(errno);
      return;
    }
    last_rx = clock_.now();
    bodies.clear();
    framer.feed(std::string_view(buf, static_cast<std::size_t>(n)), bodies);
    for (const auto& body : bodies) {
      if (body.rfind("sEA", 0) == 0) continue;  // subscription acknowledgement
      auto scan = parseScanTelegram(body);
      if (!scan) {
        ++parse_errors_;
        std::lock_guard<std::mutex> lock(mutex_);
        last_error_ = scan.error().message;
        continue;
      }
      scan->stamp = last_rx;
      scan->vehicle_from_laser = options_.vehicle_from_laser;
      scan->range_max = options_.range_max;
      auto snapshot = std::make_shared<const LaserScan>(std::move(*scan));
      {
        std::lock_guard<std::mutex> lock(mutex_);
        latest_ = std::move(snapshot);
      }
      ++scans_;
    }
  }
}

SickEmulator::SickEmulator(Source next, double period_s) : next_(std::move(next)), period_s_(period_s) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  ::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  ::listen(listen_fd_, 4);
  socklen_t len = sizeof(addr);
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  thread_ = std::thread([this] { run(); });
}

SickEmulator::~SickEmulator() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  ::close(listen_fd_);
}

void SickEmulator::dropClients() { drop_ = true; }

void SickEmulator::run() {
  unsigned counter = 0;
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const int fd = ::accept(listen_fd_, nullptr, nullptr);
    if (fd < 0) continue;
    // Wait for the subscription telegram.
    char buf[256];
    pollfd q{fd, POLLIN, 0};
    if (::poll(&q, 1, 1000) <= 0 || ::recv(fd, buf, sizeof(buf), 0) <= 0) {
      ::close(fd);
      continue;
    }
    sendAll(fd, std::string(1, kStx) + "sEA LMDscandata 1" + std::string(1, kEtx));
    drop_ = false;
    while (!stop_ && !drop_) {
      if (!sendAll(fd, std::string(1, kStx) + next_(counter++) + std::string(1, kEtx))) break;
      sleepFor(period_s_);
    }
    ::close(fd);
  }
}

}  // namespace bisnav::laser
