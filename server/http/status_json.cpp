#include "server/http/status_json.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

namespace bisnav::http {
namespace {

std::string isoNowMs() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

double finiteOr0(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

Json poseJson(const Pose2& p) { return Json{{"x", finiteOr0(p.x)}, {"y", finiteOr0(p.y)}, {"theta", finiteOr0(p.theta)}}; }

Json replanJson(const ReplanInfo& r) {
  return Json{{"sequence", r.sequence}, {"reason", r.reason}, {"status", r.status}, {"t", r.t},
              {"planningTime", r.planning_time}, {"pathId", r.path_id.empty() ? Json(nullptr) : Json(r.path_id)},
              {"message", r.message}, {"peopleMarginM", r.people_margin}};
}

Json missionJson(const MissionView& m) {
  const auto& s = m.snapshot;
  Json j{{"state", std::string(mission::stateName(s.state))},
         {"since", s.since},
         {"reason", s.reason},
         {"mapId", s.map_id ? Json(*s.map_id) : Json(nullptr)},
         {"goal", s.goal ? poseJson(*s.goal) : Json(nullptr)},
         {"pathId", s.path_id ? Json(*s.path_id) : Json(nullptr)},
         {"revision", s.revision},
         {"allowed", m.allowed},
         {"replans", m.replans},
         {"lastReplan", m.last_replan ? replanJson(*m.last_replan) : Json(nullptr)}};
  return j;
}

Json pathJson(const PathSummary& p, std::size_t max_points) {
  Json pts = Json::array();
  const std::size_t n = p.points.size();
  const std::size_t step = n > max_points && max_points > 1 ? (n + max_points - 2) / (max_points - 1) : 1;
  for (std::size_t i = 0; i < n; i += step) {
    const auto& q = p.points[i];
    pts.push_back({finiteOr0(q[0]), finiteOr0(q[1]), finiteOr0(q[2]), finiteOr0(q[3])});
  }
  if (n > 0 && (n - 1) % step != 0) {
    const auto& q = p.points.back();
    pts.push_back({q[0], q[1], q[2], q[3]});
  }
  return Json{{"pathId", p.path_id}, {"length", p.length},      {"duration", p.duration}, {"cusps", p.cusps},
              {"planningTime", p.planning_time}, {"seed", p.seed}, {"points", std::move(pts)}};
}

Json missionReplyJson(const MissionView& m) {
  return Json{{"mission", missionJson(m)}, {"path", m.path ? pathJson(*m.path) : Json(nullptr)}};
}

Json leaseJson(const std::optional<ControlLease::Holder>& h, const Principal* viewer) {
  if (!h) return Json{{"held", false}, {"mine", false}};
  return Json{{"held", true},
              {"user", h->user},
              {"session", h->session_id.substr(0, 8)},
              {"since", h->since},
              {"mine", viewer != nullptr && viewer->session_id == h->session_id}};
}

Json meJson(const Principal& p) {
  Json j{{"username", p.user},
         {"role", std::string(roleName(p.role))},
         {"auth", p.kind == AuthKind::kCookie ? "cookie" : "token"},
         {"expiresAt", p.expires_at}};
  if (p.kind == AuthKind::kCookie) j["csrfToken"] = p.csrf;
  return j;
}

std::string operatingMode(mission::MissionState s, const std::string& control_mode) {
  using S = mission::MissionState;
  if (s == S::kMapping || control_mode == "manual") return "MANUAL";
  if (s == S::kExecuting || s == S::kReplanning || s == S::kPaused) return "AUTOMATIC";
  return "SERVICE";
}

Json stateJson(const TelemetryFrame* f, const MissionView& m, const Json& lease, std::uint64_t header_id,
               const std::string& serial) {
  static const TelemetryFrame kEmpty{};
  const TelemetryFrame& t = f ? *f : kEmpty;
  const auto& s = m.snapshot;
  Json errors = Json::array();
  for (const auto& e : t.errors) {
    errors.push_back({{"errorType", e.type}, {"errorLevel", e.level}, {"errorDescription", e.description}});
  }
  if (!f) errors.push_back({{"errorType", "noTelemetry"}, {"errorLevel", "WARNING"},
                            {"errorDescription", "the control loop has not published a tick yet"}});
  // Speed of R from the speed of F: only the sign and magnitude are needed for "driving".
  const bool driving = std::abs(t.v) > 0.01;
  Json j{
      {"headerId", header_id},
      {"timestamp", isoNowMs()},
      {"version", "2.0.0"},
      {"manufacturer", "bisnav"},
      {"serialNumber", serial},
      {"orderId", s.path_id ? *s.path_id : std::string()},
      {"orderUpdateId", 0},
      {"lastNodeId", ""},
      {"lastNodeSequenceId", 0},
      {"nodeStates", Json::array()},
      {"edgeStates", Json::array()},
      {"actionStates", Json::array()},
      {"information", Json::array()},
      {"operatingMode", operatingMode(s.state, t.control_mode)},
      {"driving", driving},
      {"paused", s.state == mission::MissionState::kPaused},
      {"newBaseRequest", false},
      {"distanceSinceLastNode", 0.0},
      {"agvPosition",
       {{"x", finiteOr0(t.pose.x)},
        {"y", finiteOr0(t.pose.y)},
        {"theta", finiteOr0(t.pose.theta)},
        {"mapId", t.map_id.empty() ? (s.map_id ? *s.map_id : std::string()) : t.map_id},
        {"positionInitialized", t.position_initialized},
        {"localizationScore", t.localization_score}}},
      {"velocity", {{"vx", finiteOr0(t.v)}, {"vy", 0.0}, {"omega", finiteOr0(t.omega)}}},
      {"batteryState", {{"batteryCharge", 100.0}, {"charging", false}}},
      {"errors", std::move(errors)},
      {"safetyState", {{"eStop", t.estop ? "MANUAL" : "NONE"}, {"fieldViolation", t.field_violation}}},
      {"controlLaw", {{"mode", t.control_mode}, {"since", t.mode_since}, {"reason", t.mode_reason}}},
      {"steering", {{"front", t.phi_front}, {"rear", t.phi_rear}}},
      {"command", {{"v", t.command.v}, {"phi", t.command.phi}}},
      {"mission", missionJson(m)},
      {"lease", lease},
      {"tick", {{"seq", t.seq}, {"periodMs", t.period_ms}, {"durationMs", t.tick_ms}, {"missed", t.missed_ticks}}},
  };
  return j;
}

}  // namespace bisnav::http
