#include "drivers/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "drivers/sim/geometry.hpp"

namespace bisnav::sim {

const char* obstacleKindName(ObstacleKind k) {
  switch (k) {
    case ObstacleKind::kBuilding: return "building";
    case ObstacleKind::kWall: return "wall";
    case ObstacleKind::kKerb: return "kerb";
    case ObstacleKind::kCar: return "car";
    case ObstacleKind::kPole: return "pole";
    case ObstacleKind::kTree: return "tree";
    case ObstacleKind::kReflector: return "reflector";
    case ObstacleKind::kOther: return "other";
  }
  return "other";
}

Result<std::shared_ptr<const World>> World::create(WorldSpec spec) {
  if (!(spec.cell_size >= 0.25 && spec.cell_size <= 50.0))
    return makeError(ErrorCode::kInvalidArgument, "world cell_size must be in [0.25, 50] m");
  for (std::size_t i = 0; i < spec.polygons.size(); ++i) {
    const auto& p = spec.polygons[i];
    const std::string what = "world '" + spec.name + "' polygon " + std::to_string(i) + (p.name.empty() ? "" : " (" + p.name + ")");
    if (p.points.size() < 3) return makeError(ErrorCode::kInvalidArgument, what + " has fewer than 3 points");
    for (const auto& q : p.points)
      if (!q.allFinite()) return makeError(ErrorCode::kInvalidArgument, what + " has a non-finite point");
    if (!(p.reflectivity >= 0.0 && p.reflectivity <= 1.0))
      return makeError(ErrorCode::kInvalidArgument, what + " reflectivity must be in [0, 1]");
  }
  for (std::size_t i = 0; i < spec.cylinders.size(); ++i) {
    const auto& c = spec.cylinders[i];
    const std::string what = "world '" + spec.name + "' cylinder " + std::to_string(i) + (c.name.empty() ? "" : " (" + c.name + ")");
    if (!c.centre.allFinite() || !(c.radius > 0.0 && c.radius < 100.0))
      return makeError(ErrorCode::kInvalidArgument, what + " needs a finite centre and a radius in (0, 100) m");
    if (!(c.reflectivity >= 0.0 && c.reflectivity <= 1.0))
      return makeError(ErrorCode::kInvalidArgument, what + " reflectivity must be in [0, 1]");
  }
  std::shared_ptr<World> w(new World(std::move(spec)));
  w->build();
  return std::shared_ptr<const World>(std::move(w));
}

World::World(WorldSpec spec) : spec_(std::move(spec)) {}

void World::build() {
  cell_ = spec_.cell_size;
  Vec2 lo(kNoHit, kNoHit), hi(-kNoHit, -kNoHit);
  for (std::size_t i = 0; i < spec_.polygons.size(); ++i) {
    const auto& pts = spec_.polygons[i].points;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      segs_.push_back({pts[k], pts[(k + 1) % pts.size()], static_cast<int>(i)});
      lo = lo.cwiseMin(pts[k]);
      hi = hi.cwiseMax(pts[k]);
    }
  }
  for (const auto& c : spec_.cylinders) {
    lo = lo.cwiseMin(c.centre - Vec2::Constant(c.radius));
    hi = hi.cwiseMax(c.centre + Vec2::Constant(c.radius));
  }
  if (!(lo.x() <= hi.x())) lo = hi = Vec2::Zero();
  min_ = lo - Vec2::Constant(cell_);
  max_ = hi + Vec2::Constant(cell_);
  nx_ = std::max(1, static_cast<int>(std::ceil((max_.x() - min_.x()) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((max_.y() - min_.y()) / cell_)));
  max_ = min_ + Vec2(nx_ * cell_, ny_ * cell_);

  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_));
  auto add = [&](const Vec2& a, const Vec2& b, int id) {
    int cx0, cy0, cx1, cy1;
    cellRange(a.cwiseMin(b), a.cwiseMax(b), &cx0, &cy0, &cx1, &cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) {
        // For segments, keep only the cells that the segment really touches (inflated by a hair).
        if (id >= 0 && (cx1 > cx0 || cy1 > cy0)) {
          const Vec2 c0 = min_ + Vec2(cx * cell_, cy * cell_), c1 = c0 + Vec2(cell_, cell_);
          const Vec2 centre = 0.5 * (c0 + c1);
          if (pointSegmentDistance(centre, a, b) > 0.7072 * cell_ + 1e-9) continue;
        }
        cells[static_cast<std::size_t>(cellIndex(cx, cy))].push_back(id);
      }
  };
  for (std::size_t i = 0; i < segs_.size(); ++i) add(segs_[i].a, segs_[i].b, static_cast<int>(i));
  for (std::size_t i = 0; i < spec_.cylinders.size(); ++i) {
    const auto& c = spec_.cylinders[i];
    add(c.centre - Vec2::Constant(c.radius), c.centre + Vec2::Constant(c.radius), -1 - static_cast<int>(i));
  }
  std::vector<std::vector<int>> pcells(cells.size());
  for (std::size_t i = 0; i < spec_.polygons.size(); ++i) {
    Vec2 plo = spec_.polygons[i].points.front(), phi = plo;
    for (const auto& q : spec_.polygons[i].points) {
      plo = plo.cwiseMin(q);
      phi = phi.cwiseMax(q);
    }
    int cx0, cy0, cx1, cy1;
    cellRange(plo, phi, &cx0, &cy0, &cx1, &cy1);
    for (int cy = cy0; cy <= cy1; ++cy)
      for (int cx = cx0; cx <= cx1; ++cx) pcells[static_cast<std::size_t>(cellIndex(cx, cy))].push_back(static_cast<int>(i));
  }
  poly_cell_start_.assign(pcells.size() + 1, 0);
  for (std::size_t k = 0; k < pcells.size(); ++k)
    poly_cell_start_[k + 1] = poly_cell_start_[k] + static_cast<std::uint32_t>(pcells[k].size());
  for (const auto& c : pcells) poly_items_.insert(poly_items_.end(), c.begin(), c.end());

  cell_start_.assign(cells.size() + 1, 0);
  for (std::size_t k = 0; k < cells.size(); ++k) cell_start_[k + 1] = cell_start_[k] + static_cast<std::uint32_t>(cells[k].size());
  items_.reserve(cell_start_.back());
  for (const auto& c : cells) items_.insert(items_.end(), c.begin(), c.end());
}

void World::cellRange(const Vec2& lo, const Vec2& hi, int* cx0, int* cy0, int* cx1, int* cy1) const {
  auto cl = [](double v, int n) { return std::clamp(static_cast<int>(std::floor(v)), 0, n - 1); };
  *cx0 = cl((lo.x() - min_.x()) / cell_, nx_);
  *cy0 = cl((lo.y() - min_.y()) / cell_, ny_);
  *cx1 = cl((hi.x() - min_.x()) / cell_, nx_);
  *cy1 = cl((hi.y() - min_.y()) / cell_, ny_);
}

void World::gather(const Vec2& lo, const Vec2& hi, std::vector<int>* ids) const {
  ids->clear();
  if (hi.x() < min_.x() || hi.y() < min_.y() || lo.x() > max_.x() || lo.y() > max_.y()) return;
  int cx0, cy0, cx1, cy1;
  cellRange(lo, hi, &cx0, &cy0, &cx1, &cy1);
  for (int cy = cy0; cy <= cy1; ++cy)
    for (int cx = cx0; cx <= cx1; ++cx) {
      const auto k = static_cast<std::size_t>(cellIndex(cx, cy));
      ids->insert(ids->end(), items_.begin() + cell_start_[k], items_.begin() + cell_start_[k + 1]);
    }
  std::sort(ids->begin(), ids->end());
  ids->erase(std::unique(ids->begin(), ids->end()), ids->end());
}

RayHit World::castRay(const Vec2& o, const Vec2& d_in, double max_range) const {
  RayHit hit;
  hit.range = max_range;
  const double n = d_in.norm();
  if (!(n > 0.0) || !(max_range > 0.0)) return hit;
  const Vec2 d = d_in / n;
  // Clip the ray to the grid box (slab method).
  double t0 = 0.0, t1 = max_range;
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-300) {
      if (o[a] < min_[a] || o[a] > max_[a]) return hit;
    } else {
      double ta = (min_[a] - o[a]) / d[a], tb = (max_[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
  }
  if (t0 > t1) return hit;
  const Vec2 p = o + d * t0;
  int cx = std::clamp(static_cast<int>(std::floor((p.x() - min_.x()) / cell_)), 0, nx_ - 1);
  int cy = std::clamp(static_cast<int>(std::floor((p.y() - min_.y()) / cell_)), 0, ny_ - 1);
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  double tmx = kNoHit, tmy = kNoHit, tdx = kNoHit, tdy = kNoHit;
  if (d.x() != 0.0) {
    tmx = (min_.x() + (cx + (sx > 0 ? 1 : 0)) * cell_ - o.x()) / d.x();
    tdx = cell_ / std::abs(d.x());
  }
  if (d.y() != 0.0) {
    tmy = (min_.y() + (cy + (sy > 0 ? 1 : 0)) * cell_ - o.y()) / d.y();
    tdy = cell_ / std::abs(d.y());
  }
  double best = max_range;
  int best_id = 0;
  bool found = false;
  while (true) {
    const auto k = static_cast<std::size_t>(cellIndex(cx, cy));
    for (std::uint32_t j = cell_start_[k]; j < cell_start_[k + 1]; ++j) {
      const int id = items_[j];
      double t;
      if (id >= 0) {
        t = raySegment(o, d, segs_[static_cast<std::size_t>(id)].a, segs_[static_cast<std::size_t>(id)].b);
      } else {
        const auto& c = spec_.cylinders[static_cast<std::size_t>(-1 - id)];
        t = rayCircle(o, d, c.centre, c.radius);
      }
      if (t < best) {
        best = t;
        best_id = id;
        found = true;
      }
    }
    const double t_exit = std::min(tmx, tmy);
    if (best <= t_exit || t_exit > t1) break;
    if (tmx < tmy) {
      cx += sx;
      tmx += tdx;
      if (cx < 0 || cx >= nx_) break;
    } else {
      cy += sy;
      tmy += tdy;
      if (cy < 0 || cy >= ny_) break;
    }
  }
  if (found) {
    hit.hit = true;
    hit.range = best;
    if (best_id >= 0) {
      hit.index = segs_[static_cast<std::size_t>(best_id)].poly;
      hit.reflectivity = spec_.polygons[static_cast<std::size_t>(hit.index)].reflectivity;
    } else {
      hit.cylinder = true;
      hit.index = -1 - best_id;
      hit.reflectivity = spec_.cylinders[static_cast<std::size_t>(hit.index)].reflectivity;
    }
  }
  return hit;
}

bool World::segmentBlocked(const Vec2& a, const Vec2& b, double inflate) const {
  thread_local std::vector<int> ids;
  const Vec2 pad = Vec2::Constant(inflate);
  gather(a.cwiseMin(b) - pad, a.cwiseMax(b) + pad, &ids);
  for (const int id : ids) {
    if (id >= 0) {
      const auto& s = segs_[static_cast<std::size_t>(id)];
      if (inflate > 0.0 ? segmentSegmentDistance(a, b, s.a, s.b) <= inflate : segmentsIntersect(a, b, s.a, s.b)) return true;
    } else {
      const auto& c = spec_.cylinders[static_cast<std::size_t>(-1 - id)];
      if (pointSegmentDistance(c.centre, a, b) <= c.radius + inflate) return true;
    }
  }
  return false;
}

double World::polygonClearance(const std::vector<Vec2>& poly, double max_dist, std::vector<ObstacleContact>* out,
                               double touch) const {
  thread_local std::vector<int> ids;
  Vec2 lo = poly.front(), hi = poly.front();
  for (const auto& p : poly) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  gather(lo - Vec2::Constant(max_dist), hi + Vec2::Constant(max_dist), &ids);
  double best = max_dist;
  std::map<int, double> per_poly;  // polygon index -> distance
  for (const int id : ids) {
    if (id >= 0) {
      const auto& s = segs_[static_cast<std::size_t>(id)];
      double d = kNoHit;
      if (pointInPolygon(s.a, poly)) {
        d = 0.0;
      } else {
        for (std::size_t i = 0, j = poly.size() - 1; i < poly.size() && d > 0.0; j = i++)
          d = std::min(d, segmentSegmentDistance(poly[j], poly[i], s.a, s.b));
      }
      auto [it, inserted] = per_poly.emplace(s.poly, d);
      if (!inserted) it->second = std::min(it->second, d);
    } else {
      const int ci = -1 - id;
      const auto& c = spec_.cylinders[static_cast<std::size_t>(ci)];
      const double d = std::max(0.0, polygonCircleDistance(poly, c.centre, c.radius));
      best = std::min(best, d);
      if (out && d <= touch) out->push_back({true, ci, d});
    }
  }
  for (auto& [pi, d] : per_poly) {
    if (d > 0.0 && pointInPolygon(poly.front(), spec_.polygons[static_cast<std::size_t>(pi)].points)) d = 0.0;
    best = std::min(best, d);
    if (out && d <= touch) out->push_back({false, pi, d});
  }
  return best;
}

bool World::nearestObstaclePoint(const Vec2& p, double radius, Vec2* nearest) const {
  thread_local std::vector<Vec2> pts;
  nearbyObstaclePoints(p, radius, &pts);
  double best = kNoHit;
  for (const auto& q : pts) {
    const double d = (q - p).norm();
    if (d < best) {
      best = d;
      *nearest = q;
    }
  }
  return best <= radius;
}

void World::nearbyObstaclePoints(const Vec2& p, double radius, std::vector<Vec2>* out) const {
  thread_local std::vector<int> ids;
  out->clear();
  gather(p - Vec2::Constant(radius), p + Vec2::Constant(radius), &ids);
  int cur_poly = -1;
  Vec2 cur_best = Vec2::Zero();
  double cur_d = kNoHit;
  auto flush = [&]() {
    if (cur_poly >= 0 && cur_d <= radius) out->push_back(cur_best);
  };
  // Segment ids of one polygon are contiguous and ids are sorted, so polygons come in runs.
  for (const int id : ids) {
    if (id >= 0) {
      const auto& s = segs_[static_cast<std::size_t>(id)];
      if (s.poly != cur_poly) {
        flush();
        cur_poly = s.poly;
        cur_d = kNoHit;
      }
      const Vec2 q = closestOnSegment(p, s.a, s.b);
      const double d = (q - p).norm();
      if (d < cur_d) {
        cur_d = d;
        cur_best = q;
      }
    } else {
      const auto& c = spec_.cylinders[static_cast<std::size_t>(-1 - id)];
      const Vec2 r = p - c.centre;
      const double n = r.norm();
      const Vec2 q = n > 1e-9 ? Vec2(c.centre + r * (c.radius / n)) : Vec2(c.centre + Vec2(c.radius, 0.0));
      if ((q - p).norm() <= radius) out->push_back(q);
    }
  }
  flush();
}

bool World::insideObstacle(const Vec2& p) const {
  if (p.x() < min_.x() || p.y() < min_.y() || p.x() >= max_.x() || p.y() >= max_.y()) return false;
  int cx, cy, cx1, cy1;
  cellRange(p, p, &cx, &cy, &cx1, &cy1);
  const auto k = static_cast<std::size_t>(cellIndex(cx, cy));
  for (std::uint32_t j = cell_start_[k]; j < cell_start_[k + 1]; ++j) {
    const int id = items_[j];
    if (id >= 0) continue;
    const auto& c = spec_.cylinders[static_cast<std::size_t>(-1 - id)];
    if ((p - c.centre).norm() <= c.radius) return true;
  }
  for (std::uint32_t j = poly_cell_start_[k]; j < poly_cell_start_[k + 1]; ++j)
    if (pointInPolygon(p, spec_.polygons[static_cast<std::size_t>(poly_items_[j])].points)) return true;
  return false;
}

}  // namespace bisnav::sim
