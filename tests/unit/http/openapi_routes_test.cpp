// The OpenAPI document and the router's table list exactly the same (method, path, access).
#include <gtest/gtest.h>

#include <set>
#include <tuple>

#include "server/http/api_routes.hpp"

namespace bisnav::http {
namespace {

TEST(OpenApi, MatchesRouteTableBothWays) {
  ApiServices s;  // handlers are never invoked here, so the other services may stay null
  s.server = std::make_shared<ServerContext>();
  addApiRoutes(s);
  std::set<std::tuple<std::string, std::string, std::string>> router, doc;
  for (const auto& r : s.server->router.routes()) {
    std::string m(beast_http::to_string(r.method));
    for (auto& ch : m) ch = static_cast<char>(std::tolower(ch));
    router.emplace(m, r.pattern, std::string(accessName(r.access)));
  }
  const auto j = Json::parse(openApiDocument());
  ASSERT_EQ(j.at("openapi").get<std::string>().substr(0, 2), "3.");
  for (auto& [path, ops] : j.at("paths").items()) {
    for (auto& [method, op] : ops.items()) doc.emplace(method, path, op.at("x-bisnav-access").get<std::string>());
  }
  for (const auto& r : router) EXPECT_TRUE(doc.count(r)) << "not in openapi.json: " << std::get<0>(r) << " " << std::get<1>(r) << " (" << std::get<2>(r) << ")";
  for (const auto& d : doc) EXPECT_TRUE(router.count(d)) << "not in the router: " << std::get<0>(d) << " " << std::get<1>(d) << " (" << std::get<2>(d) << ")";
  EXPECT_EQ(router.size(), doc.size());
}

TEST(Router, MatchesPlaceholdersAndRejectsTrailingGarbage) {
  Router r;
  r.add(Route{beast_http::verb::get, "/api/v1/maps/{id}", Access::kViewer, {}, 1, ""});
  auto m = r.match(beast_http::verb::get, "/api/v1/maps/carpark");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.params.at("id"), "carpark");
  EXPECT_EQ(r.match(beast_http::verb::get, "/api/v1/maps/a/b").route, nullptr);
  EXPECT_EQ(r.match(beast_http::verb::get, "/api/v1/maps/").route, nullptr);
  auto post = r.match(beast_http::verb::post, "/api/v1/maps/x");
  EXPECT_EQ(post.route, nullptr);
  EXPECT_TRUE(post.path_known);  // -> 405
}

}  // namespace
}  // namespace bisnav::http
