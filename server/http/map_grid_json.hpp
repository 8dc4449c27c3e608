#pragma once
// JSON shape of GET /api/v1/maps/{id}/grid (docs/api.md "Map grid"): the stored obstacle grid as
// base64 of width*height bytes (row-major, row 0 at the bottom, OccupancyGrid values 0 free,
// 100 occupied, 255 unknown) plus the landmark positions (m, map frame).
// Pure functions, no state; thread-safe.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navigation/core/grid.hpp"

namespace bisnav::http {

// Standard base64 (RFC 4648 §4, '+' '/', '=' padding), no line breaks.
inline std::string base64Encode(const std::uint8_t* data, std::size_t n) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const std::uint32_t v = (std::uint32_t{data[i]} << 16) | (std::uint32_t{data[i + 1]} << 8) | data[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < n) {
    const bool two = i + 1 < n;
    const std::uint32_t v = (std::uint32_t{data[i]} << 16) | (two ? std::uint32_t{data[i + 1]} << 8 : 0U);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += two ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

inline nlohmann::json mapGridJson(const std::string& id, const OccupancyGrid& grid, const std::vector<Vec2>& landmarks) {
  const GridGeometry& g = grid.geometry;
  nlohmann::json lm = nlohmann::json::array();
  for (const Vec2& p : landmarks) lm.push_back({p.x(), p.y()});
  return nlohmann::json{{"id", id},
                        {"width", g.width},
                        {"height", g.height},
                        {"resolution", g.resolution},
                        {"origin", {g.origin.x(), g.origin.y()}},
                        {"encoding", "base64-u8"},
                        {"cells", base64Encode(grid.cells.data(), grid.cells.size())},
                        {"landmarks", lm}};
}

}  // namespace bisnav::http
