// base64 encoder (RFC 4648 test vectors) and the GET /api/v1/maps/{id}/grid JSON shape.
#include <gtest/gtest.h>

#include "server/http/map_grid_json.hpp"

namespace bisnav::http {
namespace {

std::string b64(const std::string& s) {
  return base64Encode(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  const std::uint8_t hi[] = {0xff, 0xfe, 0xfd};
  EXPECT_EQ(base64Encode(hi, 3), "//79");
}

TEST(MapGridJson, ShapeAndCells) {
  OccupancyGrid g;
  g.geometry.width = 3;
  g.geometry.height = 2;
  g.geometry.resolution = 0.1;
  g.geometry.origin = Vec2(-1.0, 2.5);
  g.cells = {OccupancyGrid::kFree, OccupancyGrid::kOccupied, OccupancyGrid::kUnknown, 0, 0, 100};
  const auto j = mapGridJson("lot", g, {Vec2(1.0, 2.0), Vec2(-3.5, 4.25)});
  EXPECT_EQ(j.at("id"), "lot");
  EXPECT_EQ(j.at("width"), 3);
  EXPECT_EQ(j.at("height"), 2);
  EXPECT_DOUBLE_EQ(j.at("resolution").get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j.at("origin")[0].get<double>(), -1.0);
  EXPECT_DOUBLE_EQ(j.at("origin")[1].get<double>(), 2.5);
  EXPECT_EQ(j.at("encoding"), "base64-u8");
  EXPECT_EQ(j.at("cells"), "AGT/AABk");  // 00 64 ff 00 00 64
  ASSERT_EQ(j.at("landmarks").size(), 2U);
  EXPECT_DOUBLE_EQ(j.at("landmarks")[1][0].get<double>(), -3.5);
  EXPECT_DOUBLE_EQ(j.at("landmarks")[1][1].get<double>(), 4.25);
}

}  // namespace
}  // namespace bisnav::http
