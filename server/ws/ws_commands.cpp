// Operator commands received on the WebSocket (docs/api.md "Client -> server"). Same rules as the
// REST routes: operator role for commands, lease for motion, STOP from anyone authenticated.
#include <boost/asio/post.hpp>

#include "server/http/status_json.hpp"
#include "server/ws/websocket_session.hpp"

namespace bisnav::ws {

using http::Json;

namespace {

Error permission(std::string_view what) {
  return makeError(ErrorCode::kPermissionDenied, std::string(what) + " needs the operator role");
}

}  // namespace

void WebSocketSession::handleCommand(const std::string& text) {
  Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return sendError(nullptr, makeError(ErrorCode::kParse, "message is not a JSON object"));
  }
  const Json id = j.contains("id") ? j.at("id") : Json(nullptr);
  if (!j.contains("type") || !j.at("type").is_string()) {
    return sendError(id, makeError(ErrorCode::kInvalidArgument, "missing string field 'type'"));
  }
  const std::string type = j.at("type").get<std::string>();
  const double now = services_.server->now ? services_.server->now() : 0.0;
  const bool is_operator = principal_.role != http::Role::kViewer;
  const auto reject = [&](std::initializer_list<std::string_view> allowed) {
    return http::rejectUnknownFields(j, allowed, "'" + type + "' message");
  };
  const auto reply = [&](const std::string& command, const Result<http::MissionView>& r) {
    services_.logCommand(&principal_, "ws", command, r.ok() ? okStatus() : Status(r.error()));
    if (!r) return sendError(id, r.error());
    sendAck(id, http::missionReplyJson(*r));
  };

  if (type == "ping") return sendJson(Json{{"type", "pong"}, {"id", id}});

  if (type == "subscribe") {
    if (auto st = reject({"type", "id", "topics", "decimation"}); !st) return sendError(id, st.error());
    unsigned topics = static_cast<unsigned>(Topic::kEvent);
    if (j.contains("topics")) {
      if (!j.at("topics").is_array()) return sendError(id, makeError(ErrorCode::kInvalidArgument, "'topics' must be an array"));
      for (const auto& t : j.at("topics")) {
        const std::string n = t.is_string() ? t.get<std::string>() : std::string();
        if (n == "telemetry" || n == "pedestrians") topics |= static_cast<unsigned>(Topic::kTelemetry);
        else if (n == "scan") topics |= static_cast<unsigned>(Topic::kScan);
        else if (n == "avoidance") topics |= static_cast<unsigned>(Topic::kAvoidance);
        else return sendError(id, makeError(ErrorCode::kInvalidArgument, "unknown topic '" + n + "'", "telemetry|scan|pedestrians|avoidance"));
      }
    } else {
      topics |= static_cast<unsigned>(Topic::kTelemetry);
    }
    unsigned dec = 1;
    if (j.contains("decimation")) {
      auto d = http::numberField(j, "decimation", 1, 100);
      if (!d) return sendError(id, d.error());
      dec = static_cast<unsigned>(*d);
    }
    topics_ = topics;
    decimation_ = dec;
    return sendAck(id, Json{{"decimation", dec}});
  }

  if (type == "stop") {
    if (auto st = reject({"type", "id", "reason"}); !st) return sendError(id, st.error());
    const Status st = services_.backend->stop("ws stop by " + principal_.user);
    services_.logCommand(&principal_, "ws", "stop", st);
    if (!st) return sendError(id, st.error());
    return sendAck(id, Json{{"stopped", true}});
  }

  if (type == "teleop") {
    if (auto st = reject({"type", "id", "v", "phi", "seq"}); !st) return sendError(id, st.error());
    if (!is_operator) return sendError(id, permission("teleop"));
    auto v = http::numberField(j, "v", -10.0, 10.0);
    if (!v) return sendError(id, v.error());
    auto phi = http::numberField(j, "phi", -1.6, 1.6);
    if (!phi) return sendError(id, phi.error());
    if (auto st = services_.lease->ensure(principal_, now); !st) return sendError(id, st.error());
    const Status st = services_.backend->teleop(*v, *phi);
    if (!st) return sendError(id, st.error());
    if (!id.is_null()) sendAck(id, Json{{"v", *v}, {"phi", *phi}});
    return;
  }

  if (type == "lease") {
    if (auto st = reject({"type", "id", "action", "force"}); !st) return sendError(id, st.error());
    if (!is_operator) return sendError(id, permission("the lease"));
    const std::string action = j.value("action", std::string());
    if (action == "acquire") {
      const bool force = j.value("force", false);
      if (force && principal_.role != http::Role::kAdmin) {
        return sendError(id, makeError(ErrorCode::kPermissionDenied, "only an admin may force the lease"));
      }
      auto r = services_.lease->acquire(principal_, force, now);
      services_.logCommand(&principal_, "ws", "lease.acquire", r ? okStatus() : Status(r.error()));
      if (!r) return sendError(id, r.error());
      return sendAck(id, http::leaseJson(*r, &principal_));
    }
    if (action == "release") {
      const bool had = services_.lease->release(principal_.session_id);
      if (!had) return sendError(id, makeError(ErrorCode::kConflict, "this session does not hold the control lease"));
      services_.logCommand(&principal_, "ws", "lease.release", okStatus());
      return sendAck(id, http::leaseJson(std::nullopt, &principal_));
    }
    return sendError(id, makeError(ErrorCode::kInvalidArgument, "lease action must be acquire|release"));
  }

  if (type == "mapping") {
    if (auto st = reject({"type", "id", "action", "mapId", "save"}); !st) return sendError(id, st.error());
    if (!is_operator) return sendError(id, permission("mapping"));
    if (auto st = services_.lease->ensure(principal_, now); !st) return sendError(id, st.error());
    const std::string action = j.value("action", std::string());
    if (action == "start") return reply("mapping.start", services_.backend->startMapping());
    if (action == "stop") {
      const bool save = j.value("save", true);
      const std::string map_id = j.value("mapId", std::string());
      if (save && !http::isSafeId(map_id)) {
        return sendError(id, makeError(ErrorCode::kInvalidArgument, "bad or missing mapId", "[A-Za-z0-9_-]{1,64}"));
      }
      Json map = nullptr;
      auto r = services_.backend->stopMapping(map_id, save, &map);
      services_.logCommand(&principal_, "ws", "mapping.stop", r.ok() ? okStatus() : Status(r.error()));
      if (!r) return sendError(id, r.error());
      Json out = http::missionReplyJson(*r);
      out["map"] = map;
      return sendAck(id, out);
    }
    return sendError(id, makeError(ErrorCode::kInvalidArgument, "mapping action must be start|stop"));
  }

  // Mission workflow commands.
  const bool mission_cmd = type == "goal" || type == "accept" || type == "searchAgain" || type == "start" ||
                           type == "cancel" || type == "pause" || type == "resume";
  if (!mission_cmd) return sendError(id, makeError(ErrorCode::kInvalidArgument, "unknown message type '" + type + "'"));
  if (auto st = reject({"type", "id", "goal", "seed"}); !st) return sendError(id, st.error());
  if (!is_operator) return sendError(id, permission(type));
  if (type == "start" || type == "resume") {
    if (auto st = services_.lease->ensure(principal_, now); !st) return sendError(id, st.error());
  }
  std::optional<std::uint64_t> seed;
  if (j.contains("seed")) {
    if (!j.at("seed").is_number_unsigned()) return sendError(id, makeError(ErrorCode::kInvalidArgument, "'seed' must be a non-negative integer"));
    seed = j.at("seed").get<std::uint64_t>();
  }
  if (type == "goal" || type == "searchAgain") {
    auto self = shared_from_this();
    auto done = [self, id, type](Result<http::MissionView> r) {
      auto p = std::make_shared<Result<http::MissionView>>(std::move(r));
      boost::asio::post(self->ws_.get_executor(), [self, id, type, p] {
        self->services_.logCommand(&self->principal_, "ws", "mission." + type, p->ok() ? okStatus() : Status(p->error()));
        if (!p->ok()) return self->sendError(id, p->error());
        self->sendAck(id, http::missionReplyJson(**p));
      });
    };
    if (type == "goal") {
      auto g = http::poseField(j, "goal");
      if (!g) return sendError(id, g.error());
      return services_.backend->planMission(*g, seed, std::move(done));
    }
    return services_.backend->searchAgain(seed, std::move(done));
  }
  if (type == "accept") return reply("mission.accept", services_.backend->accept());
  if (type == "start") return reply("mission.start", services_.backend->start());
  if (type == "cancel") return reply("mission.cancel", services_.backend->cancel());
  if (type == "pause") return reply("mission.pause", services_.backend->pause());
  return reply("mission.resume", services_.backend->resume());
}

}  // namespace bisnav::ws
