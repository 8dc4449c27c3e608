#pragma once
// JSON shapes of docs/api.md built from the typed snapshots (State, Mission, Path, Lease, Me).
// Pure functions; called on the io thread, never on the control thread.
#include <optional>

#include "server/http/api_backend.hpp"
#include "server/http/auth.hpp"
#include "server/http/control_lease.hpp"
#include "server/http/http_types.hpp"

namespace bisnav::http {

Json poseJson(const Pose2& p);
Json replanJson(const ReplanInfo& r);
Json missionJson(const MissionView& m);
// Path with points decimated to at most max_points (keeps first and last).
Json pathJson(const PathSummary& p, std::size_t max_points = 2000);
Json missionReplyJson(const MissionView& m);  // {mission, path}
Json leaseJson(const std::optional<ControlLease::Holder>& h, const Principal* viewer);
Json meJson(const Principal& p);
// VDA 5050-shaped state; frame may be null before the first tick.
Json stateJson(const TelemetryFrame* frame, const MissionView& m, const Json& lease, std::uint64_t header_id,
               const std::string& serial);
// VDA operatingMode for a mission state and control mode.
std::string operatingMode(mission::MissionState s, const std::string& control_mode);

}  // namespace bisnav::http
