#include "server/http/http_types.hpp"

#include <cmath>

namespace bisnav::http {

Response jsonResponse(unsigned version, bool keep_alive, int status, const Json& body) {
  Response res{static_cast<beast_http::status>(status), version};
  res.set(beast_http::field::content_type, "application/json");
  res.set(beast_http::field::cache_control, "no-store");
  res.keep_alive(keep_alive);
  res.body() = body.dump(-1, ' ', false, Json::error_handler_t::replace);
  res.prepare_payload();
  return res;
}

Json errorJson(const Error& e) {
  return Json{{"code", std::string(errorCodeName(e.code))}, {"message", e.message}, {"details", e.details}};
}

Response errorResponse(unsigned version, bool keep_alive, const Error& e, const Json& extra) {
  Json body = errorJson(e);
  if (extra.is_object()) {
    for (auto it = extra.begin(); it != extra.end(); ++it) body[it.key()] = it.value();
  }
  return jsonResponse(version, keep_alive, httpStatus(e.code), body);
}

Status rejectUnknownFields(const Json& obj, std::initializer_list<std::string_view> allowed, std::string_view where) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (auto a : allowed) ok = ok || (a == it.key());
    if (!ok) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return makeError(ErrorCode::kInvalidArgument,
                       "unknown field '" + it.key() + "' in " + std::string(where),
                       "allowed: " + (list.empty() ? std::string("(none)") : list));
    }
  }
  return okStatus();
}

Result<Json> parseJsonObject(std::string_view body, std::initializer_list<std::string_view> allowed, bool allow_empty) {
  if (body.empty()) {
    if (allow_empty) return Json::object();
    return makeError(ErrorCode::kInvalidArgument, "request body is empty, a JSON object is expected");
  }
  Json j = Json::parse(body.begin(), body.end(), nullptr, false);
  if (j.is_discarded()) {
    // Re-parse with exceptions only to get the byte position for the message.
    try {
      Json ignored = Json::parse(body.begin(), body.end());
    (void)ignored;
    } catch (const Json::parse_error& e) {
      return makeError(ErrorCode::kParse, "request body is not valid JSON", e.what());
    }
    return makeError(ErrorCode::kParse, "request body is not valid JSON");
  }
  if (!j.is_object()) return makeError(ErrorCode::kInvalidArgument, "request body must be a JSON object");
  if (auto st = rejectUnknownFields(j, allowed, "request body"); !st) return st.error();
  return j;
}

Result<double> numberField(const Json& obj, std::string_view key, double lo, double hi) {
  const std::string k(key);
  if (!obj.contains(k)) return makeError(ErrorCode::kInvalidArgument, "missing field '" + k + "'");
  const Json& v = obj.at(k);
  if (!v.is_number()) return makeError(ErrorCode::kInvalidArgument, "field '" + k + "' must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) {
    return makeError(ErrorCode::kInvalidArgument, "field '" + k + "' is out of range",
                     "allowed [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return d;
}

Result<std::string> stringField(const Json& obj, std::string_view key, std::size_t max_len) {
  const std::string k(key);
  if (!obj.contains(k)) return makeError(ErrorCode::kInvalidArgument, "missing field '" + k + "'");
  const Json& v = obj.at(k);
  if (!v.is_string()) return makeError(ErrorCode::kInvalidArgument, "field '" + k + "' must be a string");
  std::string s = v.get<std::string>();
  if (s.size() > max_len) {
    return makeError(ErrorCode::kInvalidArgument, "field '" + k + "' is too long",
                     "at most " + std::to_string(max_len) + " characters");
  }
  return s;
}

Result<Pose2> poseField(const Json& obj, std::string_view key) {
  const std::string k(key);
  if (!obj.contains(k) || !obj.at(k).is_object()) {
    return makeError(ErrorCode::kInvalidArgument, "field '" + k + "' must be an object {x, y, theta}");
  }
  const Json& p = obj.at(k);
  if (auto st = rejectUnknownFields(p, {"x", "y", "theta"}, "'" + k + "'"); !st) return st.error();
  auto x = numberField(p, "x", -1e5, 1e5);
  if (!x) return x.error();
  auto y = numberField(p, "y", -1e5, 1e5);
  if (!y) return y.error();
  double theta = 0.0;
  if (p.contains("theta")) {
    auto t = numberField(p, "theta", -100.0, 100.0);
    if (!t) return t.error();
    theta = wrapAngle(*t);
  }
  return Pose2{*x, *y, theta};
}

bool isSafeId(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace bisnav::http
