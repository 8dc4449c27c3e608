#pragma once
// Telemetry fan-out (issue 7 item 5). After each control tick the control thread calls notify():
// a lock-free flag and, when no publish is pending, one write(2) of 8 bytes to an eventfd that the
// io thread waits on (start()). The control thread takes no user-space lock shared with the
// networking threads (an asio post would take the io_context's mutex, which a preempted io thread
// may hold: priority inversion). On the io thread the hub serialises the newest frame
// ONCE per topic (telemetry, scan, avoidance) plus mission/lease events when their revision
// changed, copies the session list under its mutex, releases it, and hands each session the
// shared immutable strings (Beast chat-multi's shared_state::send, with bounded session queues).
// If the io thread falls behind, notifications coalesce: only the newest frame is serialised.
// Thread-safety: notify() from any thread; join/leave/publish from the io thread or any thread.
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/http/api_routes.hpp"

namespace bisnav::ws {

class WebSocketSession;

enum class Topic : unsigned { kTelemetry = 1, kScan = 2, kAvoidance = 4, kEvent = 8 };

class TelemetryHub : public std::enable_shared_from_this<TelemetryHub> {
 public:
  TelemetryHub(boost::asio::io_context& ioc, http::ApiServices& services);
  ~TelemetryHub();
  // Arms the eventfd wait on the io_context (call once after construction, before notify()).
  void start();

  void join(const std::shared_ptr<WebSocketSession>& s);
  void leave(const WebSocketSession* s);
  std::size_t sessions() const;

  // Control thread: a new frame is available from the backend.
  void notify();
  // io thread: serialise and fan out the newest frame (public for tests).
  void publishLatest();
  // Sends an event string to every session (never dropped).
  void broadcastEvent(std::shared_ptr<const std::string> msg);

  std::uint64_t framesSerialised() const { return frames_.load(); }
  // True while at least one session subscribes to the avoidance topic (any thread): the backend
  // then asks the mission runner for the fused distribution (it costs a grid copy per tick).
  bool avoidanceWanted() const { return avoidance_wanted_.load(std::memory_order_relaxed); }

 private:
  std::vector<std::shared_ptr<WebSocketSession>> snapshotSessions();
  void armWake();

  boost::asio::io_context& ioc_;
  int wake_fd_ = -1;  // eventfd: control thread -> io thread
  std::unique_ptr<boost::asio::posix::stream_descriptor> wake_;
  std::uint64_t wake_buf_ = 0;
  http::ApiServices& services_;
  std::atomic<bool> pending_{false};
  mutable std::mutex mu_;
  std::vector<std::weak_ptr<WebSocketSession>> sessions_;
  std::uint64_t last_seq_ = 0;              // io thread only
  std::uint64_t last_mission_rev_ = ~0ull;  // io thread only
  std::uint64_t last_lease_rev_ = ~0ull;    // io thread only
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<bool> avoidance_wanted_{false};
};

// JSON text of the telemetry / scan messages of docs/api.md.
std::string telemetryMessage(const http::TelemetryFrame& f, const http::MissionView& m);
std::string scanMessage(const http::TelemetryFrame& f);
std::string avoidanceMessage(const http::TelemetryFrame& f);  // f.avoidance must be set

}  // namespace bisnav::ws
