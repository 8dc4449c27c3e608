#include "server/ws/telemetry_hub.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <boost/asio/post.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "server/http/status_json.hpp"
#include "server/ws/websocket_session.hpp"

namespace bisnav::ws {

using http::Json;

namespace {
double f0(double v) { return std::isfinite(v) ? v : 0.0; }
}  // namespace

std::string telemetryMessage(const http::TelemetryFrame& f, const http::MissionView& m) {
  Json peds = Json::array();
  for (const auto& p : f.pedestrians) peds.push_back({{"id", p.id}, {"x", f0(p.x)}, {"y", f0(p.y)}, {"vx", f0(p.vx)}, {"vy", f0(p.vy)}});
  Json errors = Json::array();
  for (const auto& e : f.errors) errors.push_back({{"errorType", e.type}, {"errorLevel", e.level}, {"errorDescription", e.description}});
  Json sectors = nullptr;
  if (f.sectors) {
    sectors = Json::array();
    for (double d : *f.sectors) sectors.push_back(f0(d));
  }
  const auto& s = m.snapshot;
  Json j{{"type", "telemetry"},
         {"seq", f.seq},
         {"t", f.t},
         {"pose", http::poseJson(f.pose)},
         {"velocity", {{"v", f0(f.v)}, {"omega", f0(f.omega)}}},
         {"steering", {{"front", f0(f.phi_front)}, {"rear", f0(f.phi_rear)}}},
         {"command", {{"v", f0(f.command.v)}, {"phi", f0(f.command.phi)}}},
         {"controlLaw", {{"mode", f.control_mode}, {"since", f.mode_since}, {"reason", f.mode_reason}}},
         {"nominal", f.nominal ? http::poseJson(*f.nominal) : Json(nullptr)},
         {"planned", f.planned ? Json{{"v", f0(f.planned->v)}, {"phi", f0(f.planned->phi)}} : Json(nullptr)},
         {"applied", {{"v", f0(f.command.v)}, {"phi", f0(f.command.phi)}}},
         {"mission",
          {{"state", std::string(mission::stateName(s.state))},
           {"pathId", s.path_id ? Json(*s.path_id) : Json(nullptr)},
           {"goal", s.goal ? http::poseJson(*s.goal) : Json(nullptr)}}},
         {"localization", {{"score", f.localization_score}, {"initialized", f.position_initialized}, {"mapId", f.map_id}}},
         {"safety", {{"eStop", f.estop ? "MANUAL" : "NONE"}, {"fieldViolation", f.field_violation}}},
         {"sectors", std::move(sectors)},
         {"pedestrians", std::move(peds)},
         {"diagnostics", {{"tickMs", f.tick_ms}, {"periodMs", f.period_ms}, {"missedTicks", f.missed_ticks}}},
         {"errors", std::move(errors)}};
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string scanMessage(const http::TelemetryFrame& f) {
  const auto& sc = *f.scan;
  Json ranges = Json::array();
  for (std::size_t i = 0; i < sc.size(); ++i) {
    const float r = sc.ranges[i];
    // Centimetre resolution keeps the message small; no return = 0.
    ranges.push_back(sc.valid(i) ? std::round(static_cast<double>(r) * 100.0) / 100.0 : 0.0);
  }
  Json j{{"type", "scan"},
         {"seq", f.seq},
         {"t", sc.stamp},
         {"pose", http::poseJson(f.pose)},
         {"vehicleFromLaser", http::poseJson(sc.vehicle_from_laser)},
         {"angleMin", sc.angle_min},
         {"angleIncrement", sc.angle_increment},
         {"rangeMax", sc.range_max},
         {"ranges", std::move(ranges)}};
  return j.dump();
}

std::string avoidanceMessage(const http::TelemetryFrame& f) {
  const auto& a = *f.avoidance;
  Json values = Json::array();
  for (float v : a.values) values.push_back(std::isfinite(v) ? static_cast<double>(v) : 0.0);
  Json j{{"type", "avoidance"},
         {"seq", f.seq},
         {"t", f.t},
         {"distribution",
          {{"vCells", a.v_cells}, {"phiCells", a.phi_cells}, {"vMin", a.v_min}, {"vMax", a.v_max},
           {"phiMin", a.phi_min}, {"phiMax", a.phi_max}, {"values", std::move(values)}}},
         {"desired", {{"v", f0(a.desired.v)}, {"phi", f0(a.desired.phi)}}},
         {"fused", {{"v", f0(a.fused.v)}, {"phi", f0(a.fused.phi)}}}};
  return j.dump();
}

TelemetryHub::TelemetryHub(boost::asio::io_context& ioc, http::ApiServices& services)
    : ioc_(ioc), services_(services) {
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) throw std::runtime_error(std::string("TelemetryHub: eventfd: ") + std::strerror(errno));
  wake_ = std::make_unique<boost::asio::posix::stream_descriptor>(ioc_, wake_fd_);  // owns and closes the fd
}

TelemetryHub::~TelemetryHub() = default;

void TelemetryHub::start() { armWake(); }

void TelemetryHub::armWake() {
  wake_->async_read_some(boost::asio::buffer(&wake_buf_, sizeof wake_buf_),
                         [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
                           if (ec == boost::asio::error::operation_aborted) return;
                           self->pending_.store(false, std::memory_order_release);
                           self->publishLatest();
                           self->armWake();
                         });
}

void TelemetryHub::join(const std::shared_ptr<WebSocketSession>& s) {
  std::lock_guard lk(mu_);
  sessions_.push_back(s);
  services_.server->metrics.ws_sessions.store(static_cast<int>(sessions_.size()));
}

void TelemetryHub::leave(const WebSocketSession* s) {
  std::lock_guard lk(mu_);
  std::erase_if(sessions_, [s](const std::weak_ptr<WebSocketSession>& w) {
    auto p = w.lock();
    return !p || p.get() == s;
  });
  services_.server->metrics.ws_sessions.store(static_cast<int>(sessions_.size()));
}

std::size_t TelemetryHub::sessions() const {
  std::lock_guard lk(mu_);
  return sessions_.size();
}

std::vector<std::shared_ptr<WebSocketSession>> TelemetryHub::snapshotSessions() {
  std::vector<std::shared_ptr<WebSocketSession>> out;
  std::lock_guard lk(mu_);
  out.reserve(sessions_.size());
  for (const auto& w : sessions_) {
    if (auto p = w.lock()) out.push_back(std::move(p));
  }
  return out;
}

void TelemetryHub::notify() {
  if (pending_.exchange(true, std::memory_order_acq_rel)) return;  // a publish is already queued
  const std::uint64_t one = 1;
  if (::write(wake_fd_, &one, sizeof one) != static_cast<ssize_t>(sizeof one)) {
    pending_.store(false, std::memory_order_release);  // counter saturated (never in practice): retry next tick
  }
}

void TelemetryHub::broadcastEvent(std::shared_ptr<const std::string> msg) {
  for (const auto& s : snapshotSessions()) s->deliver(Topic::kEvent, msg, 0);
}

void TelemetryHub::publishLatest() {
  const auto frame = services_.backend->telemetry();
  const http::MissionView mission = services_.backend->mission();
  const auto sessions = snapshotSessions();
  // Events first: mission transitions and lease changes (never dropped).
  if (mission.snapshot.revision != last_mission_rev_) {
    last_mission_rev_ = mission.snapshot.revision;
    auto msg = std::make_shared<const std::string>(
        Json{{"type", "mission"}, {"mission", http::missionJson(mission)},
             {"path", mission.path ? http::pathJson(*mission.path) : Json(nullptr)}}
            .dump());
    for (const auto& s : sessions) s->deliver(Topic::kEvent, msg, 0);
  }
  const auto lease_rev = services_.lease->revision();
  if (lease_rev != last_lease_rev_) {
    last_lease_rev_ = lease_rev;
    auto msg = std::make_shared<const std::string>(
        Json{{"type", "lease"}, {"lease", http::leaseJson(services_.lease->holder(), nullptr)}}.dump());
    for (const auto& s : sessions) s->deliver(Topic::kEvent, msg, 0);
  }
  if (!frame || frame->seq == last_seq_) return;
  last_seq_ = frame->seq;
  frames_.fetch_add(1, std::memory_order_relaxed);
  if (sessions.empty()) return;  // nobody listens: do not serialise
  auto tel = std::make_shared<const std::string>(telemetryMessage(*frame, mission));
  std::shared_ptr<const std::string> scan;
  if (frame->scan && frame->scan_is_new) scan = std::make_shared<const std::string>(scanMessage(*frame));
  bool want_avoid = false;
  for (const auto& s : sessions) want_avoid = want_avoid || (s->topics() & static_cast<unsigned>(Topic::kAvoidance)) != 0;
  avoidance_wanted_.store(want_avoid, std::memory_order_relaxed);
  std::shared_ptr<const std::string> avoid;
  if (want_avoid && frame->avoidance) avoid = std::make_shared<const std::string>(avoidanceMessage(*frame));
  for (const auto& s : sessions) {
    s->deliver(Topic::kTelemetry, tel, frame->seq);
    if (scan) s->deliver(Topic::kScan, scan, frame->seq);
    if (avoid) s->deliver(Topic::kAvoidance, avoid, frame->seq);
  }
}

}  // namespace bisnav::ws
