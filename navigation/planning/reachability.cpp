#include "navigation/planning/internal/reachability.hpp"

#include <vector>

namespace bisnav::planning_internal {

bool sameFreeComponent(const DistanceField& f, const Vec2& a, const Vec2& b, double r) {
  const GridGeometry& g = f.geometry;
  const int ca = g.col(a.x()), ra = g.row(a.y()), cb = g.col(b.x()), rb = g.row(b.y());
  if (!g.contains(ca, ra) || !g.contains(cb, rb)) return false;
  const auto fr = static_cast<float>(r);
  std::vector<std::uint8_t> seen(g.cells(), 0);
  std::vector<int> stack;
  auto push = [&](int c, int rr) {
    if (!g.contains(c, rr)) return;
    const std::size_t i = g.index(c, rr);
    if (seen[i] || f.dist[i] < fr) return;
    seen[i] = 1;
    stack.push_back(static_cast<int>(i));
  };
  // The start cell itself is accepted (its pose was checked exactly).
  seen[g.index(ca, ra)] = 1;
  stack.push_back(static_cast<int>(g.index(ca, ra)));
  const std::size_t target = g.index(cb, rb);
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    if (static_cast<std::size_t>(i) == target) return true;
    const int c = i % g.width, rr = i / g.width;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc)
        if (dr || dc) {
          if (g.contains(c + dc, rr + dr) && g.index(c + dc, rr + dr) == target) return true;
          push(c + dc, rr + dr);
        }
  }
  return false;
}

}  // namespace bisnav::planning_internal
