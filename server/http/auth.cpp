#include "server/http/auth.hpp"

#include <sodium.h>
#include <sys/stat.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace bisnav::http {
namespace {

struct SodiumInit {
  SodiumInit() {
    if (sodium_init() < 0) std::abort();  // start-up programmer/system error
  }
};
void ensureSodium() { static SodiumInit init; }

std::string toHex(const unsigned char* p, std::size_t n) {
  std::string out(n * 2, '0');
  sodium_bin2hex(out.data(), out.size() + 1, p, n);
  return out;
}

std::string tokenHash(std::string_view token) {
  ensureSodium();
  unsigned char h[crypto_generichash_BYTES];
  crypto_generichash(h, sizeof h, reinterpret_cast<const unsigned char*>(token.data()), token.size(), nullptr, 0);
  return toHex(h, sizeof h);
}

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::int64_t unixNow() { return static_cast<std::int64_t>(std::time(nullptr)); }

}  // namespace

std::string_view roleName(Role r) {
  switch (r) {
    case Role::kViewer: return "viewer";
    case Role::kOperator: return "operator";
    case Role::kAdmin: return "admin";
  }
  return "viewer";
}

std::optional<Role> roleFromName(std::string_view n) {
  if (n == "viewer") return Role::kViewer;
  if (n == "operator") return Role::kOperator;
  if (n == "admin") return Role::kAdmin;
  return std::nullopt;
}

std::string randomHex(std::size_t n_bytes) {
  ensureSodium();
  std::vector<unsigned char> b(n_bytes);
  randombytes_buf(b.data(), b.size());
  return toHex(b.data(), b.size());
}

bool constantTimeEqual(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  return sodium_memcmp(a.data(), b.data(), a.size()) == 0;
}

Status checkPasswordPolicy(std::string_view password) {
  if (password.size() < 8) return makeError(ErrorCode::kInvalidArgument, "password too short", "at least 8 characters");
  if (password.size() > 256) return makeError(ErrorCode::kInvalidArgument, "password too long", "at most 256 bytes");
  return okStatus();
}

Result<std::string> hashPassword(std::string_view password) {
  ensureSodium();
  if (auto st = checkPasswordPolicy(password); !st) return st.error();
  char out[crypto_pwhash_STRBYTES];
  if (crypto_pwhash_str_alg(out, password.data(), password.size(), crypto_pwhash_OPSLIMIT_INTERACTIVE,
                            crypto_pwhash_MEMLIMIT_INTERACTIVE, crypto_pwhash_ALG_ARGON2ID13) != 0) {
    return makeError(ErrorCode::kInternal, "password hashing failed (out of memory?)");
  }
  return std::string(out);
}

bool verifyPassword(const std::string& hash, std::string_view password) {
  ensureSodium();
  if (hash.rfind("$argon2id$", 0) != 0) return false;  // only Argon2id is accepted
  return crypto_pwhash_str_verify(hash.c_str(), password.data(), password.size()) == 0;
}

// ---------------------------------------------------------------- AuthStore

AuthStore::AuthStore(std::string file) : file_(std::move(file)), mu_(std::make_unique<std::mutex>()) {}
AuthStore::AuthStore(AuthStore&&) noexcept = default;
AuthStore& AuthStore::operator=(AuthStore&&) noexcept = default;

Result<AuthStore> AuthStore::open(std::string file) {
  AuthStore s(file);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return s;
  std::ifstream in(file);
  if (!in) return makeError(ErrorCode::kIo, "cannot read user file", file);
  std::stringstream ss;
  ss << in.rdbuf();
  const auto j = nlohmann::json::parse(ss.str(), nullptr, false);
  const auto corrupt = [&](const std::string& what) { return makeError(ErrorCode::kCorrupt, "user file " + file + ": " + what); };
  if (j.is_discarded() || !j.is_object()) return corrupt("not a JSON object");
  try {
    for (const auto& u : j.value("users", nlohmann::json::array())) {
      auto role = roleFromName(u.at("role").get<std::string>());
      if (!role) return corrupt("bad role for user " + u.at("username").get<std::string>());
      s.users_.push_back({u.at("username").get<std::string>(), *role, u.at("hash").get<std::string>()});
    }
    for (const auto& t : j.value("tokens", nlohmann::json::array())) {
      auto role = roleFromName(t.at("role").get<std::string>());
      if (!role) return corrupt("bad role for token " + t.at("name").get<std::string>());
      s.tokens_.push_back({t.at("name").get<std::string>(), *role, t.at("hash").get<std::string>(),
                           t.value("created", std::string())});
    }
  } catch (const nlohmann::json::exception& e) {
    return corrupt(e.what());
  }
  return s;
}

Status AuthStore::saveLocked() const {
  nlohmann::json j{{"version", 1}, {"users", nlohmann::json::array()}, {"tokens", nlohmann::json::array()}};
  for (const auto& u : users_) j["users"].push_back({{"username", u.username}, {"role", roleName(u.role)}, {"hash", u.hash}});
  for (const auto& t : tokens_) {
    j["tokens"].push_back({{"name", t.name}, {"role", roleName(t.role)}, {"hash", t.hash}, {"created", t.created}});
  }
  std::error_code ec;
  const std::filesystem::path p(file_);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path(), ec);
  const std::string tmp = file_ + ".tmp";
  {
    const mode_t old = ::umask(077);
    std::ofstream out(tmp, std::ios::trunc);
    ::umask(old);
    if (!out) return makeError(ErrorCode::kIo, "cannot write user file", tmp);
    out << j.dump(2) << "\n";
    if (!out) return makeError(ErrorCode::kIo, "cannot write user file", tmp);
  }
  std::filesystem::rename(tmp, file_, ec);
  if (ec) return makeError(ErrorCode::kIo, "cannot replace user file", file_ + ": " + ec.message());
  return okStatus();
}

bool AuthStore::empty() const {
  std::lock_guard lk(*mu_);
  return users_.empty();
}

std::vector<AuthStore::User> AuthStore::users() const {
  std::lock_guard lk(*mu_);
  return users_;
}

std::vector<AuthStore::Token> AuthStore::tokens() const {
  std::lock_guard lk(*mu_);
  return tokens_;
}

std::optional<AuthStore::User> AuthStore::findUser(std::string_view username) const {
  std::lock_guard lk(*mu_);
  for (const auto& u : users_) {
    if (u.username == username) return u;
  }
  return std::nullopt;
}

Status AuthStore::putUser(User u) {
  std::lock_guard lk(*mu_);
  bool replaced = false;
  for (auto& x : users_) {
    if (x.username == u.username) {
      x = u;
      replaced = true;
    }
  }
  if (!replaced) users_.push_back(std::move(u));
  return saveLocked();
}

Status AuthStore::removeUser(std::string_view username) {
  std::lock_guard lk(*mu_);
  const auto n = std::erase_if(users_, [&](const User& u) { return u.username == username; });
  if (n == 0) return makeError(ErrorCode::kNotFound, "no user '" + std::string(username) + "'");
  return saveLocked();
}

Result<std::string> AuthStore::createToken(std::string_view name, Role role) {
  std::lock_guard lk(*mu_);
  for (const auto& t : tokens_) {
    if (t.name == name) return makeError(ErrorCode::kConflict, "token '" + std::string(name) + "' exists");
  }
  std::string clear = "bsn_" + randomHex(32);
  tokens_.push_back({std::string(name), role, tokenHash(clear), isoNow()});
  if (auto st = saveLocked(); !st) {
    tokens_.pop_back();
    return st.error();
  }
  return clear;
}

Status AuthStore::removeToken(std::string_view name) {
  std::lock_guard lk(*mu_);
  const auto n = std::erase_if(tokens_, [&](const Token& t) { return t.name == name; });
  if (n == 0) return makeError(ErrorCode::kNotFound, "no token '" + std::string(name) + "'");
  return saveLocked();
}

std::optional<Principal> AuthStore::verifyToken(std::string_view token) const {
  if (token.rfind("bsn_", 0) != 0 || token.size() > 200) return std::nullopt;
  const std::string h = tokenHash(token);
  std::lock_guard lk(*mu_);
  for (const auto& t : tokens_) {
    if (constantTimeEqual(t.hash, h)) {
      return Principal{"token:" + t.name, t.role, AuthKind::kToken, "token:" + t.name, {}, 0};
    }
  }
  return std::nullopt;
}

// ---------------------------------------------------------------- SessionStore

Principal SessionStore::create(const std::string& user, Role role) {
  Principal p{user, role, AuthKind::kCookie, randomHex(32), randomHex(16), unixNow() + ttl_.count()};
  std::lock_guard lk(mu_);
  sessions_[p.session_id] = p;
  return p;
}

std::optional<Principal> SessionStore::find(std::string_view id) {
  if (id.size() != 64) return std::nullopt;
  std::lock_guard lk(mu_);
  auto it = sessions_.find(id);
  if (it == sessions_.end()) return std::nullopt;
  if (it->second.expires_at <= unixNow()) {
    sessions_.erase(it);
    return std::nullopt;
  }
  return it->second;
}

void SessionStore::remove(std::string_view id) {
  std::lock_guard lk(mu_);
  auto it = sessions_.find(id);
  if (it != sessions_.end()) sessions_.erase(it);
}

std::vector<std::string> SessionStore::removeUser(std::string_view user) {
  std::vector<std::string> ids;
  std::lock_guard lk(mu_);
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    if (it->second.user == user) {
      ids.push_back(it->first);
      it = sessions_.erase(it);
    } else {
      ++it;
    }
  }
  return ids;
}

std::vector<std::string> SessionStore::sweep() {
  std::vector<std::string> ids;
  const auto now = unixNow();
  std::lock_guard lk(mu_);
  for (auto it = sessions_.begin(); it != sessions_.end();) {
    if (it->second.expires_at <= now) {
      ids.push_back(it->first);
      it = sessions_.erase(it);
    } else {
      ++it;
    }
  }
  return ids;
}

std::size_t SessionStore::size() const {
  std::lock_guard lk(mu_);
  return sessions_.size();
}

// ---------------------------------------------------------------- LoginRateLimiter

int LoginRateLimiter::retryAfter(const std::string& key, std::chrono::steady_clock::time_point now) {
  std::lock_guard lk(mu_);
  auto it = failures_.find(key);
  if (it == failures_.end()) return 0;
  auto& q = it->second;
  while (!q.empty() && now - q.front() >= window_) q.pop_front();
  if (q.empty()) {
    failures_.erase(it);
    return 0;
  }
  if (static_cast<int>(q.size()) < max_) return 0;
  const auto wait = std::chrono::duration_cast<std::chrono::seconds>(q.front() + window_ - now).count();
  return static_cast<int>(std::max<long>(1, wait));
}

void LoginRateLimiter::fail(const std::string& key, std::chrono::steady_clock::time_point now) {
  std::lock_guard lk(mu_);
  if (failures_.size() > 10000) failures_.clear();  // bound memory under a spray of addresses
  auto& q = failures_[key];
  q.push_back(now);
  while (static_cast<int>(q.size()) > max_) q.pop_front();
}

void LoginRateLimiter::succeed(const std::string& key) {
  std::lock_guard lk(mu_);
  failures_.erase(key);
}

}  // namespace bisnav::http
