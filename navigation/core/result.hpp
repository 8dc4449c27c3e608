#pragma once
// Outcomes as values. A closed set of error codes; each maps one-to-one to an HTTP status
// (httpStatus) and a stable string (errorCodeName) for the JSON body {code, message, details}.
#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace bisnav {

enum class ErrorCode {
  kInvalidArgument,   // 400 malformed or out-of-range input
  kParse,             // 400 text that does not parse (JSON, YAML, log line)
  kUnauthenticated,   // 401
  kPermissionDenied,  // 403
  kNotFound,          // 404
  kConflict,          // 409 invalid state transition, lease held by another session
  kTooLarge,          // 413
  kCorrupt,           // 422 file with bad checksum, version or structure
  kRateLimited,       // 429
  kInternal,          // 500
  kIo,                // 500 file system / device failure
  kUnavailable,       // 503 backend not ready, stale input
  kTimeout,           // 504
  kCancelled,         // 499 (client closed / operator cancelled)
};

std::string_view errorCodeName(ErrorCode c);
int httpStatus(ErrorCode c);

struct Error {
  ErrorCode code = ErrorCode::kInternal;
  std::string message;  // one line, names what is wrong
  std::string details;  // optional: file:line, key, allowed range

  std::string toString() const;
};

inline Error makeError(ErrorCode c, std::string message, std::string details = {}) {
  return Error{c, std::move(message), std::move(details)};
}

// std::expected-like result (C++23's is not in GCC 12's libstdc++ C++20 mode).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}           // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}       // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { assert(ok()); return std::get<0>(v_); }
  const T& value() const& { assert(ok()); return std::get<0>(v_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { assert(!ok()); return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Result<void>.
struct Ok {};
using Status = Result<Ok>;
inline Status okStatus() { return Ok{}; }

}  // namespace bisnav
