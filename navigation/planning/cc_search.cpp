// Flat-space search with curvature-continuous primitives (see internal/cc_search.hpp).
#include "navigation/planning/internal/cc_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "navigation/planning/internal/disc_sweep.hpp"
#include "navigation/planning/internal/rs_search.hpp"

namespace bisnav::planning_internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// One integration step of length ds with kappa moving linearly k0 -> k1: exact on arcs and lines
// (closed form), Simpson's rule on clothoid pieces (error ~1e-9 m per step). Shared by the search and
// the reconstruction, so both give bit-identical states.
inline void stepFlat(FlatConfig& q, int dir, double k0, double k1, double ds) {
  const double t1 = q.tau + dir * ds * 0.5 * (k0 + k1);
  if (std::abs(k1 - k0) < 1e-12) {
    if (std::abs(k0) < 1e-9) {
      q.x += dir * ds * std::cos(q.tau);
      q.y += dir * ds * std::sin(q.tau);
    } else {
      q.x += (std::sin(t1) - std::sin(q.tau)) / k0;
      q.y -= (std::cos(t1) - std::cos(q.tau)) / k0;
    }
  } else {
    const double tm = q.tau + dir * ds * (3.0 * k0 + k1) / 8.0;
    q.x += dir * ds * (std::cos(q.tau) + 4.0 * std::cos(tm) + std::cos(t1)) / 6.0;
    q.y += dir * ds * (std::sin(q.tau) + 4.0 * std::sin(tm) + std::sin(t1)) / 6.0;
  }
  q.tau = t1;
  q.kappa = k1;
}

// The search prunes on (x, y, heading) only: curvature and direction stay continuous state of
// the node that got there first (hybrid A*); the goal tree keeps them in its key.
constexpr std::uint64_t kSearchKeyMask = (std::uint64_t{1} << 48) - 1;
constexpr double kSampleStep = 0.01;       // m, output spacing of the reconstructed primitives
constexpr double kIntegrationStep = 0.1;  // m

inline double towards(double k, double target, double dk) {
  return k < target ? std::min(target, k + dk) : std::max(target, k - dk);
}

int substeps(double length, double max_step) { return std::max(1, static_cast<int>(std::ceil(length / max_step - 1e-9))); }

struct Node {
  FlatConfig q;
  double g = 0.0;
  double f = 0.0;
  int parent = -1;
  int dir = 0;          // direction of the primitive that led here (0 at the root)
  double target = 0.0;  // primitive: kappa target
  double sigma = 0.0;   // primitive: sharpness
  double length = 0.0;  // primitive: length (doubles: the lazy check and the reconstruction
                        // integrate exactly the primitive the search generated)
  float clear = 0.0f;   // footprint clearance at q (lower bound; valid once checked)
  bool checked = true;  // the primitive from the parent was swept (lazily, when taken from open)
  bool h_full = true;   // f includes the Reeds-Shepp part of the heuristic (lazily, likewise)
};

}  // namespace

double discRadiusAroundH(const VehicleModel& model, double resolution) {
  const Vec2 h = model.flatPointBody(0.0);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Vec2& p : model.params().footprint) {
    xmin = std::min(xmin, p.x()); xmax = std::max(xmax, p.x());
    ymin = std::min(ymin, p.y()); ymax = std::max(ymax, p.y());
  }
  return std::max(0.0, std::min({h.x() - xmin, xmax - h.x(), h.y() - ymin, ymax - h.y()}) - 1.5 * resolution);
}

CoarseFree CoarseFree::build(const DistanceField& field, double disc_radius, double cell_m) {
  CoarseFree out;
  const GridGeometry& f = field.geometry;
  const int ratio = std::max(1, static_cast<int>(std::lround(cell_m / f.resolution)));
  out.g.resolution = f.resolution * ratio;
  out.g.origin = f.origin;
  out.g.width = (f.width + ratio - 1) / ratio;
  out.g.height = (f.height + ratio - 1) / ratio;
  out.free.assign(static_cast<std::size_t>(out.g.width) * out.g.height, 0);
  // A coarse cell is passable if the disc fits at some fine cell inside it (optimistic: admissible).
  for (int r = 0; r < f.height; ++r)
    for (int c = 0; c < f.width; ++c)
      if (field.dist[f.index(c, r)] >= disc_radius) out.free[out.g.index(c / ratio, r / ratio)] = 1;
  return out;
}

HolonomicHeuristic::HolonomicHeuristic(const CoarseFree& cf, const Vec2& goal_h) : g_(cf.g), free_(cf.free) {
  d_.assign(free_.size(), std::numeric_limits<float>::infinity());
  const int gc = g_.col(goal_h.x()), gr = g_.row(goal_h.y());
  if (!g_.contains(gc, gr)) return;
  const int gi = static_cast<int>(g_.index(gc, gr));
  free_[gi] = 1;
  d_[gi] = 0.0f;
  open_.push({0.0f, gi});
}

// Dijkstra from the goal, resumed on demand (lazy): runs until cell i is settled (its distance
// <= the last distance taken from the queue) or the queue is empty (then i is unreachable).
void HolonomicHeuristic::settle(int i) const {
  const float h = static_cast<float>(g_.resolution), hd = static_cast<float>(g_.resolution * std::sqrt(2.0));
  while (!open_.empty() && !(d_[i] <= frontier_)) {
    const auto [d, j] = open_.top();
    open_.pop();
    if (d > d_[j]) continue;
    frontier_ = d;
    const int c = j % g_.width, r = j / g_.width;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        const int nc = c + dc, nr = r + dr;
        if (!g_.contains(nc, nr)) continue;
        const int ni = static_cast<int>(g_.index(nc, nr));
        if (!free_[ni]) continue;
        const float nd = d + ((dr && dc) ? hd : h);
        if (nd < d_[ni]) {
          d_[ni] = nd;
          open_.push({nd, ni});
        }
      }
  }
  if (open_.empty()) frontier_ = std::numeric_limits<float>::infinity();
}

double HolonomicHeuristic::at(const Vec2& p) const {
  const int c = g_.col(p.x()), r = g_.row(p.y());
  if (!g_.contains(c, r)) return kInf;
  const int i = static_cast<int>(g_.index(c, r));
  if (!free_[i]) return kInf;
  if (!(d_[i] <= frontier_)) settle(i);
  const float d = d_[i];
  return std::isfinite(d) ? d : kInf;
}

std::vector<FlatPoint> samplePrimitive(const FlatConfig& q0, int dir, double kappa_target, double sigma,
                                       double length, double max_step, double out_step) {
  const int n = substeps(length, max_step);
  const double ds = length / n;
  const int sub = std::max(1, static_cast<int>(std::ceil(ds / out_step - 1e-9)));
  std::vector<FlatPoint> pts;
  pts.reserve(static_cast<std::size_t>(n * sub) + 1);
  auto push = [&](const FlatConfig& q, double s, double dk) {
    FlatPoint p;
    p.p = Vec2(q.x, q.y);
    p.tau = q.tau;
    p.kappa = q.kappa;
    p.dkappa_ds = dk;
    p.s = s;
    p.dir = dir;
    pts.push_back(p);
  };
  FlatConfig q = q0;
  for (int i = 0; i < n; ++i) {
    const double k0 = q.kappa, k1 = towards(k0, kappa_target, sigma * ds);
    const double rate = (k1 - k0) / ds;
    // Intermediate samples from the step's start (not chained): the chain of step ends stays
    // identical to the search's.
    for (int j = 0; j < sub; ++j) {
      FlatConfig p = q;
      if (j > 0) stepFlat(p, dir, k0, k0 + (k1 - k0) * j / sub, ds * j / sub);
      push(p, i * ds + ds * j / sub, rate);
    }
    stepFlat(q, dir, k0, k1, ds);
  }
  push(q, length, 0.0);
  return pts;
}

CcSearchResult ccSearch(const LocalPlanner& lp, const DistanceField& field, const HolonomicHeuristic& hol,
                        const FlatConfig& start, const FlatConfig& goal, const CcSearchOptions& o,
                        std::mt19937_64& rng, const ConnectFn& connect, const std::function<bool()>& hard_stop) {
  CcSearchResult res;
  using Item = std::pair<double, int>;
  if (!hol.reachable(Vec2(start.x, start.y))) {
    res.unreachable = true;
    return res;
  }

  // Integration step of the primitives (exact on arcs, Simpson on clothoid pieces); the footprint
  // checks are placed by the sweep's free motion, inside steps where needed, not at step ends.
  const double max_step = kIntegrationStep;
  // The primitive's integration without the sweep (the node's state; bit-identical to the
  // reconstruction by samplePrimitive).
  auto integrate = [&](FlatConfig& q, int dir, double target, double sigma, double length) {
    const int n = substeps(length, max_step);
    const double ds = length / n;
    for (int i = 1; i <= n; ++i) stepFlat(q, dir, q.kappa, towards(q.kappa, target, sigma * ds), ds);
  };
  // Integrates one primitive from q with its certified footprint sweep (disc_sweep.hpp: `sw` holds
  // the per-disc state at q); false on collision. *c_end: certified clearance lower bound at the end.
  // Two sweep pieces, each with motion bounds uniform along it: the clothoid (kappa moving at
  // sigma), then the arc; the check poses are integrated along it (steps <= max_step).
  auto drive = [&](DiscSweep& sw, FlatConfig& q, int dir, double target, double sigma, double length, double* c_end) {
    const double k0 = q.kappa;
    FlatConfig cur = q;
    double s_cur = 0.0;
    auto at = [&](double s_t) {
      while (s_cur < s_t - 1e-12) {
        const double ds = std::min(max_step, s_t - s_cur);
        stepFlat(cur, dir, cur.kappa, towards(cur.kappa, target, sigma * ds), ds);
        s_cur += ds;
      }
      return cur;
    };
    const double s_c = std::min(length, std::abs(target - k0) / sigma);
    const double k_c = towards(k0, target, sigma * s_c);
    if (s_c > 0.0 && !sw.advance(s_c + lp.shiftPerKappa() * std::abs(k_c - k0), s_c * std::max(std::abs(k0), std::abs(k_c)),
                                 [&](double f) { return at(f * s_c); }))
      return false;
    const double s_a = length - s_c;
    if (s_a > 0.0 && !sw.advance(s_a, s_a * std::abs(k_c), [&](double f) { return at(s_c + f * s_a); })) return false;
    integrate(q, dir, target, sigma, length);
    // The primitive's end is a node: every disc certified above the margin there.
    if (!sw.settle(q)) return false;
    *c_end = sw.lowerBound();
    return true;  // tau is not wrapped: legs stay continuous (the lattice key wraps it)
  };
  DiscSweep sweep_at_node(lp, lp.margin()), sweep(lp, lp.margin());

  const double rs_rho = o.rs_radius;
  auto heuristic = [&](const FlatConfig& q) {
    const double hh = hol.at(Vec2(q.x, q.y));
    if (!std::isfinite(hh)) return kInf;
    FlatConfig a = q, b = goal;
    a.kappa = b.kappa = 0.0;
    // Forward-only: the Dubins length (the RS one ignores the turn-around a car that cannot reverse
    // must drive, so the search floods everything nearer in RS length before it finds one).
    return std::max(hh, wordLength(o.allow_reverse ? rsWord(a, b, rs_rho) : dubinsWord(a, b, rs_rho)));
  };
  const int half = std::max(1, o.kappa_levels / 2);
  std::vector<double> targets;
  for (int j = -half; j <= half; ++j) targets.push_back(o.kappa_max * j / half);
  const double cell = o.xy_cell_m, hbin = 2.0 * kPi / std::max(8, o.heading_bins);
  const Vec2 org = field.geometry.origin;
  auto keyAt = [&](const FlatConfig& q, int dir, double cell) -> std::uint64_t {
    const auto ix = static_cast<std::uint64_t>(std::max(0.0, std::floor((q.x - org.x()) / cell)));
    const auto iy = static_cast<std::uint64_t>(std::max(0.0, std::floor((q.y - org.y()) / cell)));
    double t = std::fmod(q.tau + 2.0 * kPi, 2.0 * kPi);
    if (t < 0) t += 2.0 * kPi;
    const auto ih = static_cast<std::uint64_t>(std::min(255.0, std::floor(t / hbin)));
    const auto ik = static_cast<std::uint64_t>(std::lround(q.kappa / o.kappa_max * half) + half);
    return (ix & 0xFFFFF) | ((iy & 0xFFFFF) << 20) | (ih << 40) | ((ik & 0xFF) << 48) |
           (static_cast<std::uint64_t>(dir > 0) << 56) | (static_cast<std::uint64_t>(dir != 0) << 57);
  };
  auto key = [&](const FlatConfig& q, int dir) { return keyAt(q, dir, cell) & kSearchKeyMask; };
  // "Search again": a seeded, smooth perturbation of the edge cost per coarse cell.
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double noise_cell = 2.0;
  const std::uint64_t noise_salt = rng();
  auto noise = [&](const FlatConfig& q) {
    if (o.cost_noise <= 0.0) return 1.0;
    const auto cx = static_cast<std::uint64_t>(std::floor((q.x - org.x()) / noise_cell));
    const auto cy = static_cast<std::uint64_t>(std::floor((q.y - org.y()) / noise_cell));
    std::uint64_t z = noise_salt ^ (cx * 0x9E3779B97F4A7C15ULL) ^ (cy * 0xC2B2AE3D27D4EB4FULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return 1.0 + o.cost_noise * static_cast<double>(z >> 11) * 0x1.0p-53;
  };

  std::vector<Node> nodes;
  nodes.reserve(4096);
  std::unordered_map<std::uint64_t, double> best;
  std::unordered_set<std::uint64_t> closed;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  Node root;
  root.q = start;
  root.f = o.heuristic_weight * heuristic(start);
  root.clear = static_cast<float>(lp.clearance(start));
  nodes.push_back(root);
  open.push({root.f, 0});
  best[key(start, 0)] = 0.0;

  // Goal tree: short primitives driven away from the goal (backwards in time), so that the steering
  // method may connect to a configuration pulled out of a tight goal (a parking slot) rather than
  // only to the goal itself. Connection targets are the tree nodes with kappa = 0.
  struct GoalNode {
    FlatConfig q;
    int parent = -1;
    int gen_dir = 0;  // direction the primitive was generated with (travel towards the goal: -gen_dir)
    double target = 0.0, sigma = 0.0, length = 0.0;
    double g = 0.0;
  };
  std::vector<GoalNode> gtree{GoalNode{goal, -1, 0, 0.0, 0.0, 0.0, 0.0}};
  {
    // Pruned on a lattice finer than one tree primitive, so that a straight chain out of a slot
    // is not cut where two of its nodes share a search cell.
    const double tree_len = std::clamp(o.primitive_m / 4.0, 0.15, 0.4);  // short: room is scarce at a tight goal
    const double tree_cell = 0.5 * tree_len;
    std::unordered_set<std::uint64_t> seen{keyAt(goal, 0, tree_cell)};
    const double tk[3] = {-o.kappa_max, 0.0, o.kappa_max};
    // Best-first towards the start (cost + straight-line distance to it), so the tree grows out of
    // a slot towards where the search comes from rather than filling the slot.
    auto toStart = [&](const FlatConfig& q) { return std::hypot(q.x - start.x, q.y - start.y); };
    // Lazy like the search: a child is swept when taken from the open list (candidates keep
    // their parent's index in gtree; gtree holds checked nodes only).
    std::vector<GoalNode> cand;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> gopen;
    auto expandTree = [&](std::size_t i) {
      for (int gd = 1; gd >= -1; gd -= 2) {
        if (gd > 0 && !o.allow_reverse) continue;  // arriving in reverse needs reverse
        for (const double t : tk) {
          const GoalNode& par = gtree[i];
          FlatConfig q = par.q;
          integrate(q, gd, t, o.sigma_max, tree_len);
          if (seen.count(keyAt(q, gd, tree_cell))) continue;
          double cost = tree_len * (gd > 0 ? o.reverse_factor : 1.0);
          if (par.gen_dir != 0 && par.gen_dir != gd) cost += o.cusp_penalty_m;
          cand.push_back(GoalNode{q, static_cast<int>(i), gd, t, o.sigma_max, tree_len, par.g + cost});
          gopen.push({par.g + cost + toStart(q), static_cast<int>(cand.size() - 1)});
        }
      }
    };
    expandTree(0);
    while (!gopen.empty() && gtree.size() < static_cast<std::size_t>(o.goal_tree_nodes) && !hard_stop()) {
      const GoalNode n = cand[static_cast<std::size_t>(gopen.top().second)];
      gopen.pop();
      const std::uint64_t nk = keyAt(n.q, n.gen_dir, tree_cell);
      if (seen.count(nk)) continue;
      const FlatConfig& pq = gtree[static_cast<std::size_t>(n.parent)].q;
      FlatConfig q = pq;
      double c_end = 0.0;
      if (!sweep.reset(pq) || !drive(sweep, q, n.gen_dir, n.target, n.sigma, n.length, &c_end)) continue;
      seen.insert(nk);
      gtree.push_back(n);
      expandTree(gtree.size() - 1);
    }
  }
  std::vector<int> targets_k0;  // connection targets, the goal first
  for (std::size_t i = 0; i < gtree.size(); ++i)
    if (std::abs(gtree[i].q.kappa) < 1e-9) targets_k0.push_back(static_cast<int>(i));

  std::vector<FlatPoint> final_leg;
  int final_node = -1, final_target = 0;
  long expansions = 0;
  while (!open.empty() && expansions < o.max_expansions && !hard_stop()) {
    const auto [f, idx] = open.top();
    open.pop();
    if (f > nodes[static_cast<std::size_t>(idx)].f + 1e-12) continue;  // stale entry
    const std::uint64_t k = key(nodes[static_cast<std::size_t>(idx)].q, nodes[static_cast<std::size_t>(idx)].dir);
    if (closed.count(k)) continue;
    if (!nodes[static_cast<std::size_t>(idx)].h_full) {
      Node& n = nodes[static_cast<std::size_t>(idx)];
      n.h_full = true;
      const double fh = n.g + o.heuristic_weight * heuristic(n.q);
      if (fh > n.f + 1e-12) {
        n.f = fh;
        open.push({fh, idx});
        continue;
      }
    }
    // Lazy collision check: a successor's primitive is swept only when the node is taken from
    // the open list (most generated nodes never are). A blocked one frees its lattice cell.
    if (!nodes[static_cast<std::size_t>(idx)].checked) {
      Node& n = nodes[static_cast<std::size_t>(idx)];
      const Node& par = nodes[static_cast<std::size_t>(n.parent)];
      FlatConfig q = par.q;
      double c_end = 0.0;
      if (!sweep.reset(par.q) || !drive(sweep, q, n.dir, n.target, n.sigma, n.length, &c_end)) {
        auto it = best.find(k);
        if (it != best.end() && it->second >= n.g) best.erase(it);
        continue;
      }
      n.clear = static_cast<float>(c_end);
      n.checked = true;
    }
    closed.insert(k);
    const Node cur = nodes[static_cast<std::size_t>(idx)];
    ++expansions;
    // Analytic expansion: try the steering method to the goal, more often near it.
    // (Far from the goal a connection is costly and almost always blocked: only within range.)
    const double h_goal = (cur.f - cur.g) / o.heuristic_weight;
    const long every = std::clamp(static_cast<long>(h_goal), 4L, 20L);
    if (h_goal <= o.connect_range_m && expansions % every == 0) {
      // The goal, then the nearest tree targets (position + heading distance, + their cost to go).
      std::vector<std::pair<double, int>> cand;
      for (const int t : targets_k0) {
        const FlatConfig& tq = gtree[static_cast<std::size_t>(t)].q;
        const double d = std::hypot(tq.x - cur.q.x, tq.y - cur.q.y) + lp.radius() * std::abs(angleDiff(tq.tau, cur.q.tau));
        cand.push_back({t == 0 ? -1.0 : d + 0.2 * gtree[static_cast<std::size_t>(t)].g, t});
      }
      const std::size_t tries = std::min<std::size_t>(cand.size(), 1 + static_cast<std::size_t>(o.goal_tree_tries));
      std::partial_sort(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(tries), cand.end());
      for (std::size_t c = 0; c < tries && final_node < 0; ++c) {
        std::vector<FlatPoint> leg = connect(cur.q, gtree[static_cast<std::size_t>(cand[c].second)].q, kInf);
        if (!leg.empty() && (o.allow_reverse || std::all_of(leg.begin(), leg.end(), [](const FlatPoint& p) { return p.dir > 0; }))) {
          final_leg = std::move(leg);
          final_node = idx;
          final_target = cand[c].second;
        }
      }
      if (final_node >= 0) break;
    }
    // Longer primitives where there is room (open car-park lanes), the base length near obstacles.
    const double base = o.primitive_m;
    const double len = cur.clear >= 3.0 * base ? 3.0 * base : cur.clear >= 1.5 * base ? 2.0 * base : base;
    for (int dir = 1; dir >= -1; dir -= 2) {
      if (dir < 0 && !o.allow_reverse) continue;
      for (const double target : targets) {
        const double dk = std::abs(target - cur.q.kappa);
        for (int fast = 0; fast < 2; ++fast) {
          const double sigma = fast ? o.sigma_max : o.sigma_smooth;
          // The fast rate only where it differs from the smooth one within this primitive.
          if (fast && dk <= o.sigma_smooth * len + 1e-9) continue;
          FlatConfig q = cur.q;
          integrate(q, dir, target, sigma, len);  // checked when taken from the open list
          double cost = len * (dir < 0 ? o.reverse_factor : 1.0) * noise(q);
          if (cur.dir != 0 && cur.dir != dir) cost += o.cusp_penalty_m;
          if (fast) cost += o.sharp_penalty;  // the car slows down for it (speed profile)
          const double g = cur.g + cost;
          const std::uint64_t nk = key(q, dir);
          auto it = best.find(nk);
          if (it != best.end() && it->second <= g) continue;
          // Lazy heuristic: the holonomic part now, the Reeds-Shepp part when the node is taken
          // from the open list (it can only raise f: the node is then queued again).
          const double hq = hol.at(Vec2(q.x, q.y));
          if (!std::isfinite(hq)) continue;
          best[nk] = g;
          Node n;
          n.checked = false;
          n.h_full = false;
          n.q = q;
          n.g = g;
          n.f = g + o.heuristic_weight * hq;
          n.parent = idx;
          n.dir = dir;
          n.target = target;
          n.sigma = sigma;
          n.length = len;
          nodes.push_back(n);
          open.push({n.f, static_cast<int>(nodes.size() - 1)});
        }
      }
    }
  }
  res.expansions = expansions;
  if (final_node < 0) return res;
  std::vector<int> chain;
  for (int i = final_node; i >= 0; i = nodes[static_cast<std::size_t>(i)].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  res.waypoints.push_back(start);
  for (std::size_t c = 1; c < chain.size(); ++c) {
    const Node& p = nodes[static_cast<std::size_t>(chain[c - 1])];
    const Node& n = nodes[static_cast<std::size_t>(chain[c])];
    res.legs.push_back(samplePrimitive(p.q, n.dir, n.target, n.sigma, n.length, max_step, kSampleStep));
    FlatConfig q = res.legs.back().back().config();
    res.waypoints.push_back(q);
  }
  res.legs.push_back(std::move(final_leg));
  // From the connection target along the goal tree to the goal: each tree primitive reversed.
  for (int t = final_target; t > 0;) {
    const GoalNode& n = gtree[static_cast<std::size_t>(t)];
    const GoalNode& par = gtree[static_cast<std::size_t>(n.parent)];
    res.waypoints.push_back(n.q);
    std::vector<FlatPoint> gen = samplePrimitive(par.q, n.gen_dir, n.target, n.sigma, n.length, max_step, kSampleStep);
    std::reverse(gen.begin(), gen.end());
    const double total = gen.front().s;
    for (std::size_t i = 0; i < gen.size(); ++i) {
      gen[i].s = total - gen[i].s;
      gen[i].dir = -n.gen_dir;
    }
    for (std::size_t i = 0; i + 1 < gen.size(); ++i)
      gen[i].dkappa_ds = (gen[i + 1].kappa - gen[i].kappa) / std::max(gen[i + 1].s - gen[i].s, 1e-12);
    gen.back().dkappa_ds = 0.0;
    gen.back().p = Vec2(par.q.x, par.q.y);  // exact tree node (the goal at the end)
    res.legs.push_back(std::move(gen));
    t = n.parent;
  }
  res.waypoints.push_back(goal);
  return res;
}

double legCost(const std::vector<FlatPoint>& leg, const CcSearchOptions& o) {
  double c = 0.0;
  bool in_sharp = false;
  for (std::size_t i = 1; i < leg.size(); ++i) {
    const double ds = leg[i].s - leg[i - 1].s;
    if (leg[i].dir != leg[i - 1].dir) c += o.cusp_penalty_m;
    c += ds * (leg[i].dir < 0 ? o.reverse_factor : 1.0);
    const bool sharp = std::abs(leg[i].kappa - leg[i - 1].kappa) > 1.01 * o.sigma_smooth * ds + 1e-12;
    if (sharp && !in_sharp) c += o.sharp_penalty;  // one per transition faster than sigma_smooth
    in_sharp = sharp;
  }
  return c;
}

void shortcutLegs(CcSearchResult& r, const ConnectFn& connect, const CcSearchOptions& o, int attempts,
                  const std::function<bool()>& hard_stop) {
  const std::size_t n = r.legs.size();
  if (n < 2) return;
  std::vector<double> cost(n);
  for (std::size_t i = 0; i < n; ++i) cost[i] = legCost(r.legs[i], o);
  // Joining a cusp-free run to a leg of another direction adds a cusp the per-leg costs miss.
  auto runCost = [&](std::size_t i, std::size_t j) {
    double c = 0.0;
    for (std::size_t k = i; k < j; ++k) {
      c += cost[k];
      if (k > i && r.legs[k].front().dir != r.legs[k - 1].back().dir) c += o.cusp_penalty_m;
    }
    return c;
  };
  std::vector<FlatConfig> wps{r.waypoints.front()};
  std::vector<std::vector<FlatPoint>> legs;
  std::size_t i = 0;
  // Early exit: after kMaxFailures connections in a row that do not shorten the chain, the rest
  // rarely does (TPCAP: ~1 in 100 attempts succeeds once the search's chain is tight).
  constexpr int kMaxFailures = 16;
  int failures = 0;
  while (i < n) {
    bool replaced = false;
    // Farthest first, then halving the span: few connections per waypoint.
    for (std::size_t span = n - i; span >= 2 && attempts > 0 && failures < kMaxFailures && !hard_stop(); span = span * 3 / 4) {
      const std::size_t j = i + span;
      --attempts;
      std::vector<FlatPoint> leg = connect(r.waypoints[i], r.waypoints[j], runCost(i, j) - 1e-6);
      ++failures;
      if (leg.empty()) continue;
      if (legCost(leg, o) >= runCost(i, j) - 1e-6) continue;
      legs.push_back(std::move(leg));
      wps.push_back(r.waypoints[j]);
      i = j;
      replaced = true;
      failures = 0;
      break;
    }
    if (!replaced) {
      legs.push_back(std::move(r.legs[i]));
      wps.push_back(r.waypoints[i + 1]);
      ++i;
    }
  }
  r.legs = std::move(legs);
  r.waypoints = std::move(wps);
}

std::vector<FlatPoint> joinLegs(const std::vector<std::vector<FlatPoint>>& legs) {
  std::vector<FlatPoint> out;
  for (const std::vector<FlatPoint>& leg : legs) {
    if (leg.empty()) continue;
    double s_off = 0.0, tau_off = 0.0;
    bool skip_first = false;
    if (!out.empty()) {
      s_off = out.back().s - leg.front().s;
      tau_off = 2.0 * kPi * std::round((out.back().tau - leg.front().tau) / (2.0 * kPi));
      skip_first = out.back().dir == leg.front().dir;
    }
    for (std::size_t k = skip_first ? 1 : 0; k < leg.size(); ++k) {
      FlatPoint p = leg[k];
      p.s += s_off;
      p.tau += tau_off;
      // A cusp keeps the joint twice: the same point, the same curvature (the legs' end curvatures
      // agree to the steering method's tolerance; take the previous leg's value exactly).
      if (k == 0 && !out.empty() && std::abs(p.kappa - out.back().kappa) < 1e-6) p.kappa = out.back().kappa;
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace bisnav::planning_internal
