#pragma once
// Helpers shared by the api_routes*.cpp files (not part of the public interface).
#include <spdlog/spdlog.h>

#include "server/http/api_routes.hpp"
#include "server/http/status_json.hpp"

namespace bisnav::http::detail {

using Ctx = std::shared_ptr<RequestContext>;

inline Route route(beast_http::verb m, std::string pattern, Access a, Handler h, std::string summary,
                   std::size_t body_limit = 64 * 1024) {
  return Route{m, std::move(pattern), a, std::move(h), body_limit, std::move(summary)};
}

// Answers a workflow result: 200 {mission, path}, or the error (409 adds "state").
inline void replyMission(ApiServices& s, const Ctx& c, const Reply& reply, const Result<MissionView>& r,
                         int ok_status = 200) {
  if (r.ok()) {
    reply(c->json(ok_status, missionReplyJson(*r)));
    return;
  }
  Json extra = nullptr;
  if (r.error().code == ErrorCode::kConflict) {
    extra = Json{{"state", std::string(mission::stateName(s.backend->mission().snapshot.state))}};
  }
  reply(c->error(r.error(), extra));
}

inline Status asStatus(const Result<MissionView>& r) { return r.ok() ? okStatus() : Status(r.error()); }

}  // namespace bisnav::http::detail
