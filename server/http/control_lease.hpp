#pragma once
// The control lease (issue 7 item 5): one operator session drives at a time, others watch.
// The holder is identified by Principal::session_id; the lease ends when that session ends
// (release(session) is called on logout, session expiry and — for token sessions — WS close).
// ensure() is the check in front of every motion command: it succeeds for the holder, takes a
// free lease implicitly, and answers kConflict naming the holder otherwise.
// Thread-safety: internally synchronised; revision() lets the telemetry fan-out notice changes.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>

#include "server/http/auth.hpp"

namespace bisnav::http {

class ControlLease {
 public:
  struct Holder {
    std::string session_id;
    std::string user;
    double since = 0.0;  // s, server uptime clock
  };

  // Acquire or renew. force (admin only; the caller checks the role) takes it from another holder.
  Result<Holder> acquire(const Principal& p, bool force, double now_s);
  // The motion-command check described above.
  Status ensure(const Principal& p, double now_s);
  // Releases if session_id holds it; returns whether it did.
  bool release(const std::string& session_id);
  std::optional<Holder> holder() const;
  bool heldBy(const std::string& session_id) const;
  std::uint64_t revision() const { return revision_.load(std::memory_order_acquire); }

 private:
  mutable std::mutex mu_;
  std::optional<Holder> holder_;
  std::atomic<std::uint64_t> revision_{0};
};

}  // namespace bisnav::http
