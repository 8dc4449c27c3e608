#include "server/http/auth.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "server/http/control_lease.hpp"
#include "server/http/http_types.hpp"

namespace bisnav::http {
namespace {

TEST(Auth, Argon2idHashVerifies) {
  auto h = hashPassword("correct horse");
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->rfind("$argon2id$", 0), 0u);
  EXPECT_TRUE(verifyPassword(*h, "correct horse"));
  EXPECT_FALSE(verifyPassword(*h, "correct horsf"));
  EXPECT_FALSE(hashPassword("short").ok());
}

TEST(Auth, StoreRoundTripAndTokens) {
  const auto file = std::filesystem::temp_directory_path() / ("bisnav-auth-" + std::to_string(::getpid()) + ".json");
  std::filesystem::remove(file);
  {
    auto s = AuthStore::open(file.string());
    ASSERT_TRUE(s.ok());
    EXPECT_TRUE(s->empty());
    ASSERT_TRUE(s->putUser({"ann", Role::kOperator, hashPassword("password1").value()}).ok());
    auto tok = s->createToken("fleet", Role::kViewer);
    ASSERT_TRUE(tok.ok());
    EXPECT_FALSE(s->createToken("fleet", Role::kViewer).ok());
    auto p = s->verifyToken(*tok);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->role, Role::kViewer);
    EXPECT_FALSE(s->verifyToken("bsn_" + std::string(64, '0')).has_value());
  }
  auto again = AuthStore::open(file.string());
  ASSERT_TRUE(again.ok());
  auto u = again->findUser("ann");
  ASSERT_TRUE(u.has_value());
  EXPECT_EQ(u->role, Role::kOperator);
  EXPECT_TRUE(verifyPassword(u->hash, "password1"));
  EXPECT_EQ(again->tokens().size(), 1u);
  EXPECT_EQ(std::filesystem::status(file).permissions() & std::filesystem::perms::others_read, std::filesystem::perms::none);
  std::filesystem::remove(file);
}

TEST(Auth, SessionsExpire) {
  SessionStore s(std::chrono::seconds(0));
  const Principal p = s.create("ann", Role::kViewer);
  EXPECT_FALSE(s.find(p.session_id).has_value());  // ttl 0: already expired
  SessionStore live(std::chrono::seconds(60));
  const Principal q = live.create("bob", Role::kAdmin);
  ASSERT_TRUE(live.find(q.session_id).has_value());
  EXPECT_EQ(live.find(q.session_id)->csrf, q.csrf);
  live.remove(q.session_id);
  EXPECT_FALSE(live.find(q.session_id).has_value());
}

TEST(Auth, RateLimiterWindow) {
  LoginRateLimiter rl(3, std::chrono::seconds(60));
  const auto t = std::chrono::steady_clock::now();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(rl.retryAfter("a", t), 0);
    rl.fail("a", t);
  }
  EXPECT_GT(rl.retryAfter("a", t), 0);
  EXPECT_EQ(rl.retryAfter("b", t), 0);
  EXPECT_EQ(rl.retryAfter("a", t + std::chrono::seconds(61)), 0);
}

TEST(Lease, OneHolderAndRelease) {
  ControlLease l;
  Principal a{"a", Role::kOperator, AuthKind::kCookie, "sa", "", 0}, b{"b", Role::kOperator, AuthKind::kToken, "sb", "", 0};
  EXPECT_TRUE(l.ensure(a, 1.0).ok());
  auto r = l.ensure(b, 2.0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kConflict);
  EXPECT_FALSE(l.release("sb"));
  EXPECT_TRUE(l.acquire(b, true, 3.0).ok());  // forced
  EXPECT_TRUE(l.heldBy("sb"));
  EXPECT_TRUE(l.release("sb"));
  EXPECT_FALSE(l.holder().has_value());
}

TEST(HttpTypes, StrictJson) {
  EXPECT_EQ(parseJsonObject("[1]", {}).error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(parseJsonObject("{", {}).error().code, ErrorCode::kParse);
  auto u = parseJsonObject(R"({"a":1,"b":2})", {"a"});
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.error().message.find("'b'"), std::string::npos);
  auto p = poseField(Json::parse(R"({"g":{"x":1,"y":2,"z":3}})"), "g");
  EXPECT_FALSE(p.ok());
  EXPECT_FALSE(isSafeId("../etc"));
  EXPECT_FALSE(isSafeId(""));
  EXPECT_TRUE(isSafeId("car_park-2"));
}

}  // namespace
}  // namespace bisnav::http
