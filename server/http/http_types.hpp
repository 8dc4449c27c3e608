#pragma once
// Shared HTTP vocabulary of bisnav_http: the request/response types, error answers
// {code, message, details} with the status from navigation/core/result.hpp, and strict JSON body
// parsing (unknown fields rejected, the message names the field).
// Thread-safety: free functions, no state.
#include <boost/beast/http.hpp>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"

namespace bisnav::http {

namespace beast_http = boost::beast::http;
using Request = beast_http::request<beast_http::string_body>;
using Response = beast_http::response<beast_http::string_body>;
using Json = nlohmann::json;

// A JSON answer (Content-Type application/json, Cache-Control no-store).
Response jsonResponse(unsigned version, bool keep_alive, int status, const Json& body);
// {code, message, details} with httpStatus(e.code); a kConflict from the workflow may add extra fields.
Response errorResponse(unsigned version, bool keep_alive, const Error& e, const Json& extra = nullptr);
Json errorJson(const Error& e);

// Parses a JSON object body. Empty body -> {} when allow_empty. Rejects non-objects and any
// top-level key not in `allowed` (kInvalidArgument "unknown field 'x'").
Result<Json> parseJsonObject(std::string_view body, std::initializer_list<std::string_view> allowed,
                             bool allow_empty = true);
// Rejects keys of an object not in `allowed`; `where` names the object in the message.
Status rejectUnknownFields(const Json& obj, std::initializer_list<std::string_view> allowed, std::string_view where);

// Typed field readers: the message names the field and the expected type/range.
Result<double> numberField(const Json& obj, std::string_view key, double lo, double hi);
Result<std::string> stringField(const Json& obj, std::string_view key, std::size_t max_len = 256);
// {x, y, theta} (theta optional, default 0); finite, |x|,|y| <= 1e5.
Result<Pose2> poseField(const Json& obj, std::string_view key);

// [A-Za-z0-9_-]{1,64}: map ids, user and token names. Never a path.
bool isSafeId(std::string_view id);

}  // namespace bisnav::http
