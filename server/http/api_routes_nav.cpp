// Navigation routes: state, factsheet, maps, mapping, missions, instant actions, lease.
#include <cmath>

#include "server/http/api_routes_internal.hpp"

namespace bisnav::http {

using detail::Ctx;
using detail::replyMission;
using detail::route;
using V = beast_http::verb;

namespace {

double nowS(const ApiServices& s) { return s.server->now ? s.server->now() : 0.0; }

// Lease check for motion commands; replies 409 and returns false when another session holds it.
bool requireLease(ApiServices& s, const Ctx& c, const Reply& reply) {
  const Status st = s.lease->ensure(*c->principal, nowS(s));
  if (!st) {
    reply(c->error(st.error()));
    return false;
  }
  return true;
}

bool checkMapId(const Ctx& c, const Reply& reply, const std::string& id) {
  if (isSafeId(id)) return true;
  reply(c->error(makeError(ErrorCode::kInvalidArgument, "bad map id", "[A-Za-z0-9_-]{1,64}; got '" + id.substr(0, 80) + "'")));
  return false;
}

std::optional<std::uint64_t> seedOf(const Json& body, Status& st) {
  if (!body.contains("seed")) return std::nullopt;
  const Json& v = body.at("seed");
  if (!v.is_number_unsigned()) {
    st = makeError(ErrorCode::kInvalidArgument, "field 'seed' must be a non-negative integer");
    return std::nullopt;
  }
  return v.get<std::uint64_t>();
}

// Wraps a MissionDone so that the answer is audited and sent.
ApiBackend::MissionDone missionDone(ApiServices& s, Ctx c, Reply reply, std::string command) {
  return [&s, c = std::move(c), reply = std::move(reply), command = std::move(command)](Result<MissionView> r) {
    s.logCommand(&*c->principal, "rest", command, detail::asStatus(r));
    replyMission(s, c, reply, r);
  };
}

void stateRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::get, "/api/v1/state", Access::kViewer, [&s](Ctx c, Reply reply) {
    const auto frame = s.backend->telemetry();
    const auto lease = leaseJson(s.lease->holder(), &*c->principal);
    reply(c->json(200, stateJson(frame.get(), s.backend->mission(), lease,
                                 s.header_id.fetch_add(1, std::memory_order_relaxed), s.serial)));
  }, "VDA 5050-shaped vehicle state"));
  router.add(route(V::get, "/api/v1/factsheet", Access::kViewer,
                   [&s](Ctx c, Reply reply) { reply(c->json(200, s.backend->factsheet())); }, "Vehicle factsheet"));
}

void mapRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::get, "/api/v1/maps", Access::kViewer, [&s](Ctx c, Reply reply) {
    auto r = s.backend->listMaps();
    if (!r) return reply(c->error(r.error()));
    reply(c->json(200, *r));
  }, "List maps"));
  router.add(route(V::get, "/api/v1/maps/{id}", Access::kViewer, [&s](Ctx c, Reply reply) {
    const std::string id = c->param("id");
    if (!checkMapId(c, reply, id)) return;
    auto r = s.backend->mapInfo(id);
    if (!r) return reply(c->error(r.error()));
    reply(c->json(200, *r));
  }, "Map metadata"));
  router.add(route(V::get, "/api/v1/maps/{id}/download", Access::kViewer, [&s](Ctx c, Reply reply) {
    const std::string id = c->param("id");
    if (!checkMapId(c, reply, id)) return;
    auto r = s.backend->mapArchive(id);
    if (!r) return reply(c->error(r.error()));
    Response res{beast_http::status::ok, c->version()};
    res.set(beast_http::field::content_type, "application/octet-stream");
    res.set(beast_http::field::content_disposition, "attachment; filename=\"" + id + ".bisnavmap\"");
    res.set(beast_http::field::cache_control, "no-store");
    res.keep_alive(c->keepAlive());
    res.body() = std::move(*r);
    res.prepare_payload();
    reply(std::move(res));
  }, "Download a map archive"));
  router.add(route(V::get, "/api/v1/maps/{id}/grid", Access::kViewer, [&s](Ctx c, Reply reply) {
    const std::string id = c->param("id");
    if (!checkMapId(c, reply, id)) return;
    auto r = s.backend->mapGrid(id);
    if (!r) return reply(c->error(r.error()));
    reply(c->json(200, *r));
  }, "Map obstacle grid and landmarks"));
  router.add(route(V::put, "/api/v1/maps/{id}", Access::kAdmin, [&s](Ctx c, Reply reply) {
    const std::string id = c->param("id");
    if (!checkMapId(c, reply, id)) return;
    if (c->req.body().empty()) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "empty map upload")));
    auto r = s.backend->uploadMap(id, c->req.body());
    s.logCommand(&*c->principal, "rest", "map.upload " + id, r ? okStatus() : Status(r.error()));
    if (!r) return reply(c->error(r.error()));
    reply(c->json(201, *r));
  }, "Upload a map archive (validated)", s.server->limits.upload_bytes));
  router.add(route(V::post, "/api/v1/maps/{id}/activate", Access::kOperator, [&s](Ctx c, Reply reply) {
    const std::string id = c->param("id");
    if (!checkMapId(c, reply, id)) return;
    auto r = s.backend->activateMap(id);
    s.logCommand(&*c->principal, "rest", "map.activate " + id, detail::asStatus(r));
    replyMission(s, c, reply, r);
  }, "Make a map the active one"));
  router.add(route(V::delete_, "/api/v1/maps/{id}", Access::kAdmin, [&s](Ctx c, Reply reply) {
    const std::string id = c->param("id");
    if (!checkMapId(c, reply, id)) return;
    const Status st = s.backend->deleteMap(id);
    s.logCommand(&*c->principal, "rest", "map.delete " + id, st);
    if (!st) return reply(c->error(st.error()));
    reply(c->json(200, Json{{"ok", true}}));
  }, "Delete a map"));

  router.add(route(V::post, "/api/v1/mapping/start", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {});
    if (!body) return reply(c->error(body.error()));
    if (!requireLease(s, c, reply)) return;
    auto r = s.backend->startMapping();
    s.logCommand(&*c->principal, "rest", "mapping.start", detail::asStatus(r));
    replyMission(s, c, reply, r);
  }, "Start a mapping drive (manual teleop)"));
  router.add(route(V::post, "/api/v1/mapping/stop", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"mapId", "save"}, false);
    if (!body) return reply(c->error(body.error()));
    bool save = true;
    if (body->contains("save")) {
      if (!body->at("save").is_boolean()) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "field 'save' must be a boolean")));
      save = body->at("save").get<bool>();
    }
    std::string id;
    if (save || body->contains("mapId")) {
      auto m = stringField(*body, "mapId", 64);
      if (!m) return reply(c->error(m.error()));
      id = *m;
      if (!checkMapId(c, reply, id)) return;
    }
    if (!requireLease(s, c, reply)) return;
    Json map = nullptr;
    auto r = s.backend->stopMapping(id, save, &map);
    s.logCommand(&*c->principal, "rest", save ? "mapping.save " + id : "mapping.abort", detail::asStatus(r));
    if (!r) return replyMission(s, c, reply, r);
    Json out = missionReplyJson(*r);
    out["map"] = map;
    reply(c->json(200, out));
  }, "Stop mapping and save (or discard) the map"));
}

void missionRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::get, "/api/v1/missions/current", Access::kViewer, [&s](Ctx c, Reply reply) {
    reply(c->json(200, missionReplyJson(s.backend->mission())));
  }, "The current mission and its path"));
  router.add(route(V::post, "/api/v1/missions", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"goal", "seed"}, false);
    if (!body) return reply(c->error(body.error()));
    auto goal = poseField(*body, "goal");
    if (!goal) return reply(c->error(goal.error()));
    Status st = okStatus();
    const auto seed = seedOf(*body, st);
    if (!st) return reply(c->error(st.error()));
    s.backend->planMission(*goal, seed, missionDone(s, c, reply, "mission.plan"));
  }, "Set a goal and plan: returns the proposed path"));
  router.add(route(V::post, "/api/v1/missions/current/accept", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {});
    if (!body) return reply(c->error(body.error()));
    missionDone(s, c, reply, "mission.accept")(s.backend->accept());
  }, "Validate the proposed path"));
  router.add(route(V::post, "/api/v1/missions/current/search-again", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"seed"});
    if (!body) return reply(c->error(body.error()));
    Status st = okStatus();
    const auto seed = seedOf(*body, st);
    if (!st) return reply(c->error(st.error()));
    s.backend->searchAgain(seed, missionDone(s, c, reply, "mission.searchAgain"));
  }, "Plan again for the same goal"));
  router.add(route(V::post, "/api/v1/missions/current/start", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {});
    if (!body) return reply(c->error(body.error()));
    if (!requireLease(s, c, reply)) return;
    missionDone(s, c, reply, "mission.start")(s.backend->start());
  }, "Execute the validated path"));
  router.add(route(V::post, "/api/v1/missions/current/cancel", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {});
    if (!body) return reply(c->error(body.error()));
    missionDone(s, c, reply, "mission.cancel")(s.backend->cancel());
  }, "Cancel the mission (the car stops)"));
}

// One VDA 5050 instant action. Returns the action state JSON.
Status runAction(ApiServices& s, const Ctx& c, const Json& a, Json& state) {
  if (!a.is_object()) return makeError(ErrorCode::kInvalidArgument, "each action must be an object");
  if (auto st = rejectUnknownFields(a, {"actionType", "actionId", "blockingType", "actionParameters"}, "action"); !st) return st;
  auto type = stringField(a, "actionType", 32);
  if (!type) return type.error();
  state = Json{{"actionId", a.value("actionId", std::string())}, {"actionType", *type}};
  std::map<std::string, Json> params;
  if (a.contains("actionParameters")) {
    const Json& ps = a.at("actionParameters");
    if (!ps.is_array()) return makeError(ErrorCode::kInvalidArgument, "actionParameters must be an array of {key, value}");
    for (const auto& p : ps) {
      if (!p.is_object() || !p.contains("key") || !p.at("key").is_string() || !p.contains("value")) {
        return makeError(ErrorCode::kInvalidArgument, "actionParameters must be an array of {key, value}");
      }
      if (auto st = rejectUnknownFields(p, {"key", "value"}, "actionParameter"); !st) return st;
      params[p.at("key").get<std::string>()] = p.at("value");
    }
  }
  const Principal& who = *c->principal;
  const bool is_operator = who.role != Role::kViewer;
  const std::string& t = *type;
  if (t == "stop") return s.backend->stop("instantAction stop by " + who.user);
  if (t != "pause" && t != "resume" && t != "cancel" && t != "initPosition") {
    return makeError(ErrorCode::kInvalidArgument, "unknown actionType '" + t + "'", "stop|pause|resume|cancel|initPosition");
  }
  if (!is_operator) return makeError(ErrorCode::kPermissionDenied, "actionType " + t + " needs the operator role");
  if (t == "pause") return detail::asStatus(s.backend->pause());
  if (t == "cancel") return detail::asStatus(s.backend->cancel());
  if (auto st = s.lease->ensure(who, nowS(s)); !st) return st;
  if (t == "resume") return detail::asStatus(s.backend->resume());
  // initPosition
  Json pose = Json::object();
  std::optional<std::string> map_id;
  for (const auto& [k, v] : params) {
    if (k == "x" || k == "y" || k == "theta") pose[k] = v;
    else if (k == "mapId" && v.is_string()) map_id = v.get<std::string>();
    else if (k == "lastNodeId") continue;
    else return makeError(ErrorCode::kInvalidArgument, "unknown initPosition parameter '" + k + "'", "x, y, theta, mapId");
  }
  if (map_id && !isSafeId(*map_id)) return makeError(ErrorCode::kInvalidArgument, "bad mapId");
  auto p = poseField(Json{{"pose", pose}}, "pose");
  if (!p) return p.error();
  return s.backend->initPosition(*p, map_id);
}

void actionRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::post, "/api/v1/instantActions", Access::kViewer, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"headerId", "timestamp", "version", "manufacturer", "serialNumber", "actions"}, false);
    if (!body) return reply(c->error(body.error()));
    if (!body->contains("actions") || !body->at("actions").is_array() || body->at("actions").empty()) {
      return reply(c->error(makeError(ErrorCode::kInvalidArgument, "field 'actions' must be a non-empty array")));
    }
    if (body->at("actions").size() > 16) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "at most 16 actions")));
    Json states = Json::array();
    for (const auto& a : body->at("actions")) {
      Json st_json;
      const Status st = runAction(s, c, a, st_json);
      s.logCommand(&*c->principal, "rest", "instantAction." + st_json.value("actionType", std::string("?")), st);
      st_json["actionStatus"] = st ? "FINISHED" : "FAILED";
      st_json["resultDescription"] = st ? std::string() : st.error().message;
      states.push_back(st_json);
      if (!st) {
        Json extra{{"actionStates", states}};
        if (st.error().code == ErrorCode::kConflict) {
          extra["state"] = std::string(mission::stateName(s.backend->mission().snapshot.state));
        }
        return reply(c->error(st.error(), extra));
      }
    }
    reply(c->json(200, Json{{"actionStates", states}}));
  }, "VDA 5050 instant actions: stop, pause, resume, cancel, initPosition"));
}

void leaseRoutes(ApiServices& s) {
  auto& router = s.server->router;
  router.add(route(V::get, "/api/v1/lease", Access::kViewer, [&s](Ctx c, Reply reply) {
    reply(c->json(200, leaseJson(s.lease->holder(), &*c->principal)));
  }, "Who holds the control lease"));
  router.add(route(V::post, "/api/v1/lease", Access::kOperator, [&s](Ctx c, Reply reply) {
    auto body = parseJsonObject(c->req.body(), {"force"});
    if (!body) return reply(c->error(body.error()));
    bool force = false;
    if (body->contains("force")) {
      if (!body->at("force").is_boolean()) return reply(c->error(makeError(ErrorCode::kInvalidArgument, "field 'force' must be a boolean")));
      force = body->at("force").get<bool>();
    }
    if (force && c->principal->role != Role::kAdmin) {
      return reply(c->error(makeError(ErrorCode::kPermissionDenied, "only an admin may force the lease")));
    }
    const auto previous = s.lease->holder();
    auto r = s.lease->acquire(*c->principal, force, nowS(s));
    if (r && force && previous && previous->session_id != c->principal->session_id) {
      (void)s.backend->stop("lease taken over by " + c->principal->user);
    }
    s.logCommand(&*c->principal, "rest", force ? "lease.force" : "lease.acquire", r ? okStatus() : Status(r.error()));
    if (!r) return reply(c->error(r.error()));
    reply(c->json(200, leaseJson(*r, &*c->principal)));
  }, "Acquire or renew the control lease"));
  router.add(route(V::delete_, "/api/v1/lease", Access::kOperator, [&s](Ctx c, Reply reply) {
    if (!s.lease->heldBy(c->principal->session_id)) {
      return reply(c->error(makeError(ErrorCode::kConflict, "this session does not hold the control lease")));
    }
    s.lease->release(c->principal->session_id);
    s.logCommand(&*c->principal, "rest", "lease.release", okStatus());
    reply(c->json(200, leaseJson(std::nullopt, &*c->principal)));
  }, "Release the control lease"));
}

}  // namespace

void addNavRoutes(ApiServices& s) {
  stateRoutes(s);
  mapRoutes(s);
  missionRoutes(s);
  actionRoutes(s);
  leaseRoutes(s);
}

}  // namespace bisnav::http
