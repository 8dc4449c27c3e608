#pragma once
// Users, roles, API tokens and browser sessions of bisnavd (issue 7 item 6).
//
// * Roles are ordered viewer < operator < admin.
// * Passwords are stored only as Argon2id strings (libsodium crypto_pwhash_str_alg, interactive
//   limits: ~64 MiB, tens of ms per hash) — run verify()/hash on a worker, never on the io thread.
// * API tokens "bsn_<64 hex>" are shown once; the file keeps their BLAKE2b hash.
// * The user/token file is JSON, written atomically (temp + rename, mode 0600).
// * Browser sessions live in memory: random 256-bit id (the cookie) and CSRF token, absolute expiry.
// Thread-safety: every class here is internally synchronised (one mutex each, never held across I/O
// except AuthStore's own file write).
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "navigation/core/result.hpp"

namespace bisnav::http {

enum class Role { kViewer = 0, kOperator = 1, kAdmin = 2 };
std::string_view roleName(Role r);
std::optional<Role> roleFromName(std::string_view name);

enum class AuthKind { kCookie, kToken };

// Who is calling. session_id identifies the lease holder: the cookie session id, or "token:<name>".
struct Principal {
  std::string user;
  Role role = Role::kViewer;
  AuthKind kind = AuthKind::kCookie;
  std::string session_id;
  std::string csrf;        // cookie sessions only
  std::int64_t expires_at = 0;  // UNIX s (cookie sessions), 0 for tokens
};

// Random hex string of n_bytes random bytes (libsodium randombytes_buf).
std::string randomHex(std::size_t n_bytes);
// Constant-time string comparison.
bool constantTimeEqual(std::string_view a, std::string_view b);

// Argon2id hashing (libsodium). hashPassword returns the encoded string.
Result<std::string> hashPassword(std::string_view password);
bool verifyPassword(const std::string& hash, std::string_view password);
// Password policy: 8..256 bytes.
Status checkPasswordPolicy(std::string_view password);

class AuthStore {
 public:
  struct User {
    std::string username;
    Role role = Role::kViewer;
    std::string hash;
  };
  struct Token {
    std::string name;
    Role role = Role::kViewer;
    std::string hash;     // hex BLAKE2b-256 of the token
    std::string created;  // ISO time
  };

  // Loads `file` (missing file = no users). Corrupt file -> kCorrupt naming the file.
  static Result<AuthStore> open(std::string file);
  AuthStore(AuthStore&&) noexcept;
  AuthStore& operator=(AuthStore&&) noexcept;

  bool empty() const;
  std::vector<User> users() const;  // hashes included (callers must not expose them)
  std::vector<Token> tokens() const;
  std::optional<User> findUser(std::string_view username) const;

  // Adds or replaces a user (hash already computed) and saves.
  Status putUser(User u);
  Status removeUser(std::string_view username);
  // Creates a token and returns its clear text (shown once). kConflict if the name exists.
  Result<std::string> createToken(std::string_view name, Role role);
  Status removeToken(std::string_view name);
  // Principal for a bearer token, or nullopt.
  std::optional<Principal> verifyToken(std::string_view token) const;

 private:
  explicit AuthStore(std::string file);
  Status saveLocked() const;

  std::string file_;
  mutable std::unique_ptr<std::mutex> mu_;
  std::vector<User> users_;
  std::vector<Token> tokens_;
};

class SessionStore {
 public:
  explicit SessionStore(std::chrono::seconds ttl) : ttl_(ttl) {}
  Principal create(const std::string& user, Role role);
  // The live session of cookie value id, or nullopt (unknown or expired; expired ones are removed).
  std::optional<Principal> find(std::string_view id);
  void remove(std::string_view id);
  // Removes sessions of a user (user deleted or role changed).
  std::vector<std::string> removeUser(std::string_view user);
  // Removes expired sessions; returns their ids (so the lease can be released).
  std::vector<std::string> sweep();
  std::size_t size() const;
  std::chrono::seconds ttl() const { return ttl_; }

 private:
  std::chrono::seconds ttl_;
  mutable std::mutex mu_;
  std::map<std::string, Principal, std::less<>> sessions_;
};

// Failed-login limiter per client key (address): after max_failures within window, deny until the
// oldest failure leaves the window. A success clears the key.
class LoginRateLimiter {
 public:
  LoginRateLimiter(int max_failures, std::chrono::seconds window) : max_(max_failures), window_(window) {}
  // Seconds to wait (0 = allowed now).
  int retryAfter(const std::string& key, std::chrono::steady_clock::time_point now);
  void fail(const std::string& key, std::chrono::steady_clock::time_point now);
  void succeed(const std::string& key);

 private:
  int max_;
  std::chrono::seconds window_;
  std::mutex mu_;
  std::map<std::string, std::deque<std::chrono::steady_clock::time_point>> failures_;
};

}  // namespace bisnav::http
