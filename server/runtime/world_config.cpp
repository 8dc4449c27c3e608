#include "server/runtime/world_config.hpp"

#include <cmath>
#include <set>

namespace bisnav {
namespace {

sim::ObstacleKind parseKind(const YamlView& v, const std::string& def) {
  const std::string k = v.oneOf("kind", def, {"building", "wall", "kerb", "car", "pole", "tree", "other"});
  if (k == "building") return sim::ObstacleKind::kBuilding;
  if (k == "wall") return sim::ObstacleKind::kWall;
  if (k == "kerb") return sim::ObstacleKind::kKerb;
  if (k == "car") return sim::ObstacleKind::kCar;
  if (k == "pole") return sim::ObstacleKind::kPole;
  if (k == "tree") return sim::ObstacleKind::kTree;
  return sim::ObstacleKind::kOther;
}

double defaultReflectivity(sim::ObstacleKind k) {
  switch (k) {
    case sim::ObstacleKind::kBuilding:
    case sim::ObstacleKind::kWall: return 0.25;
    case sim::ObstacleKind::kCar: return 0.2;
    case sim::ObstacleKind::kKerb: return 0.15;
    case sim::ObstacleKind::kTree: return 0.1;
    case sim::ObstacleKind::kReflector: return 0.95;
    default: return 0.2;
  }
}

Vec2 point(const YamlView& v, std::string_view key) {
  const auto xy = v.list(key);
  if (xy.size() != 2) v.fail(key, "must be [x, y]");
  return {xy[0].asNumber(), xy[1].asNumber()};
}

std::vector<Vec2> box(const Vec2& c, double length, double width, double heading) {
  const double ch = std::cos(heading), sh = std::sin(heading);
  std::vector<Vec2> out;
  for (const auto& [a, b] : {std::pair{0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}}) {
    const double x = a * length, y = b * width;
    out.emplace_back(c.x() + ch * x - sh * y, c.y() + sh * x + ch * y);
  }
  // counter-clockwise: (+,+) (-,+) (-,-) (+,-)
  return out;
}

}  // namespace

sim::WorldSpec parseWorld(const YamlView& w) {
  w.rejectUnknown({"name", "cell_size", "polygons", "rectangles", "car_rows", "cylinders", "reflectors"});
  sim::WorldSpec spec;
  spec.name = w.string("name", "world");
  spec.cell_size = w.number("cell_size", 2.0, 0.25, 50.0);
  if (auto ps = w.optional("polygons")) {
    for (const auto& p : ps->items()) {
      p.rejectUnknown({"kind", "name", "points", "reflectivity"});
      sim::PolygonObstacle o;
      o.kind = parseKind(p, "building");
      o.name = p.string("name", "");
      for (const auto& q : p.list("points")) {
        const auto xy = q.items();
        if (xy.size() != 2) q.fail("", "each point must be [x, y]");
        o.points.emplace_back(xy[0].asNumber(), xy[1].asNumber());
      }
      if (o.points.size() < 3) p.fail("points", "a polygon needs at least 3 points");
      o.reflectivity = p.number("reflectivity", defaultReflectivity(o.kind), 0.0, 1.0);
      spec.polygons.push_back(std::move(o));
    }
  }
  if (auto rs = w.optional("rectangles")) {
    for (const auto& r : rs->items()) {
      r.rejectUnknown({"kind", "name", "centre", "size", "heading_deg", "reflectivity"});
      sim::PolygonObstacle o;
      o.kind = parseKind(r, "wall");
      o.name = r.string("name", "");
      const auto size = r.list("size");
      if (size.size() != 2) r.fail("size", "must be [length, width]");
      const double len = size[0].asNumber(), wid = size[1].asNumber();
      if (!(len > 0.0 && wid > 0.0)) r.fail("size", "length and width must be > 0");
      o.points = box(point(r, "centre"), len, wid, rad(r.number("heading_deg", 0.0, -360.0, 360.0)));
      o.reflectivity = r.number("reflectivity", defaultReflectivity(o.kind), 0.0, 1.0);
      spec.polygons.push_back(std::move(o));
    }
  }
  if (auto cr = w.optional("car_rows")) {
    int row_no = 0;
    for (const auto& r : cr->items()) {
      r.rejectUnknown({"name", "start", "direction_deg", "count", "pitch", "car_size", "car_heading_deg", "skip",
                       "reflectivity"});
      const Vec2 start = point(r, "start");
      const double dir = rad(r.number("direction_deg", 0.0, -360.0, 360.0));
      const int count = r.integer("count", 1, 1, 1000);
      const double pitch = r.number("pitch", 2.6, 0.5, 50.0);
      const auto size = r.list("car_size");
      if (size.size() != 2) r.fail("car_size", "must be [length, width]");
      const double len = size[0].asNumber(), wid = size[1].asNumber();
      if (!(len > 0.0 && wid > 0.0 && len < 30.0 && wid < 10.0)) r.fail("car_size", "must be in (0, 30] x (0, 10] m");
      const double heading = rad(r.number("car_heading_deg", 90.0, -360.0, 360.0));
      std::set<int> skip;
      if (r.has("skip"))
        for (const auto& s : r.list("skip")) {
          const double k = s.asNumber();
          if (k != std::floor(k) || k < 0 || k >= count) s.fail("", "skip index must be an integer in [0, count)");
          skip.insert(static_cast<int>(k));
        }
      std::string def_name = "row";
      def_name += std::to_string(row_no);
      const std::string name = r.string("name", def_name);
      const double refl = r.number("reflectivity", defaultReflectivity(sim::ObstacleKind::kCar), 0.0, 1.0);
      for (int k = 0; k < count; ++k) {
        if (skip.count(k)) continue;
        sim::PolygonObstacle o;
        o.kind = sim::ObstacleKind::kCar;
        o.name = name;
        o.name += '.';
        o.name += std::to_string(k);
        o.points = box(start + k * pitch * Vec2(std::cos(dir), std::sin(dir)), len, wid, heading);
        o.reflectivity = refl;
        spec.polygons.push_back(std::move(o));
      }
      ++row_no;
    }
  }
  if (auto cs = w.optional("cylinders")) {
    for (const auto& c : cs->items()) {
      c.rejectUnknown({"kind", "name", "centre", "radius", "reflectivity"});
      sim::CylinderObstacle o;
      o.kind = parseKind(c, "pole");
      o.name = c.string("name", "");
      o.centre = point(c, "centre");
      o.radius = c.number("radius", 0.01, 20.0);
      o.reflectivity = c.number("reflectivity", defaultReflectivity(o.kind), 0.0, 1.0);
      spec.cylinders.push_back(std::move(o));
    }
  }
  if (auto rs = w.optional("reflectors")) {
    int k = 0;
    for (const auto& c : rs->items()) {
      c.rejectUnknown({"name", "centre", "radius", "reflectivity"});
      sim::CylinderObstacle o;
      o.kind = sim::ObstacleKind::kReflector;
      std::string def_name = "R";
      def_name += std::to_string(k++);
      o.name = c.string("name", def_name);
      o.centre = point(c, "centre");
      o.radius = c.number("radius", 0.05, 0.005, 1.0);
      o.reflectivity = c.number("reflectivity", 0.95, 0.0, 1.0);
      spec.cylinders.push_back(std::move(o));
    }
  }
  return spec;
}

Result<sim::WorldSpec> loadWorldFile(const std::string& path) {
  return toResult([&] {
    const YamlView doc = YamlView::loadFile(path);
    doc.rejectUnknown({"world"});
    return parseWorld(doc.child("world"));
  });
}

}  // namespace bisnav
