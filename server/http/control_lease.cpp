#include "server/http/control_lease.hpp"

namespace bisnav::http {

Result<ControlLease::Holder> ControlLease::acquire(const Principal& p, bool force, double now_s) {
  std::lock_guard lk(mu_);
  if (holder_ && holder_->session_id != p.session_id && !force) {
    return makeError(ErrorCode::kConflict, "control lease held by " + holder_->user,
                     "session of " + holder_->user + " since t=" + std::to_string(holder_->since) + " s");
  }
  if (!holder_ || holder_->session_id != p.session_id) {
    holder_ = Holder{p.session_id, p.user, now_s};
    revision_.fetch_add(1, std::memory_order_acq_rel);
  }
  return *holder_;
}

Status ControlLease::ensure(const Principal& p, double now_s) {
  auto r = acquire(p, false, now_s);
  if (!r) return r.error();
  return okStatus();
}

bool ControlLease::release(const std::string& session_id) {
  std::lock_guard lk(mu_);
  if (!holder_ || holder_->session_id != session_id) return false;
  holder_.reset();
  revision_.fetch_add(1, std::memory_order_acq_rel);
  return true;
}

std::optional<ControlLease::Holder> ControlLease::holder() const {
  std::lock_guard lk(mu_);
  return holder_;
}

bool ControlLease::heldBy(const std::string& session_id) const {
  std::lock_guard lk(mu_);
  return holder_ && holder_->session_id == session_id;
}

}  // namespace bisnav::http
