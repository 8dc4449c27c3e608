#include "server/runtime/vehicle_config.hpp"

#include "navigation/kinematics/vehicle_model.hpp"

namespace bisnav {

VehicleParams parseVehicle(const YamlView& v) {
  v.rejectUnknown({"name", "wheelbase", "track_width", "coupling", "limits", "body", "footprint", "laser"});
  VehicleParams p;
  p.name = v.string("name", "vehicle");
  p.wheelbase = v.number("wheelbase", 0.1, 10.0);
  p.track_width = v.number("track_width", 0.9, 0.1, 5.0);

  const YamlView c = v.child("coupling");
  c.rejectUnknown({"type", "k", "table"});
  const std::string type = c.oneOf("type", "linear", {"linear", "table"});
  if (type == "linear") {
    p.coupling.kind = SteeringCoupling::Kind::kLinear;
    p.coupling.k = c.number("k", -1.0, 1.0, /*hi_open=*/true);
  } else {
    p.coupling.kind = SteeringCoupling::Kind::kTable;
    for (const auto& row : c.list("table")) {
      const auto pair = row.items();
      if (pair.size() != 2) row.fail("", "each table row must be [phi, phi_rear]");
      p.coupling.table_phi.push_back(pair[0].asNumber());
      p.coupling.table_phi_rear.push_back(pair[1].asNumber());
    }
  }

  const YamlView l = v.child("limits");
  l.rejectUnknown({"phi_max", "phi_rate_max", "v_max", "v_reverse_max", "a_max", "j_max", "a_lat_max"});
  p.limits.phi_max = l.number("phi_max", 1e-3, 1.2);
  p.limits.phi_rate_max = l.number("phi_rate_max", p.limits.phi_rate_max, 1e-3, 10.0);
  p.limits.v_max = l.number("v_max", p.limits.v_max, 0.01, 30.0);
  p.limits.v_reverse_max = l.number("v_reverse_max", p.limits.v_reverse_max, 0.0, 30.0);
  p.limits.a_max = l.number("a_max", p.limits.a_max, 0.01, 20.0);
  p.limits.j_max = l.number("j_max", p.limits.j_max, 0.01, 100.0);
  p.limits.a_lat_max = l.number("a_lat_max", p.limits.a_lat_max, 0.01, 20.0);

  if (v.has("footprint") && v.has("body")) v.fail("footprint", "give either body or footprint, not both");
  if (v.has("footprint")) {
    for (const auto& pt : v.list("footprint")) {
      const auto xy = pt.items();
      if (xy.size() != 2) pt.fail("", "each footprint vertex must be [x, y]");
      p.footprint.emplace_back(xy[0].asNumber(), xy[1].asNumber());
    }
    if (p.footprint.size() < 3) v.fail("footprint", "needs at least 3 vertices");
  } else {
    const YamlView b = v.child("body");
    b.rejectUnknown({"rear_overhang", "front_overhang", "width"});
    p.footprint = VehicleParams::rectangle(p.wheelbase, b.number("rear_overhang", 0.0, 5.0),
                                           b.number("front_overhang", 0.0, 5.0), b.number("width", 0.2, 5.0));
  }
  if (v.has("laser")) {
    const YamlView s = v.child("laser");
    s.rejectUnknown({"x", "y", "theta"});
    p.vehicle_from_laser = Pose2{s.number("x", -10.0, 10.0), s.number("y", 0.0, -10.0, 10.0),
                                 s.number("theta", 0.0, -3.15, 3.15)};
  } else {
    p.vehicle_from_laser = Pose2{p.footprint[1].x(), 0.0, 0.0};
  }
  return p;
}

Result<VehicleParams> loadVehicleFile(const std::string& path) {
  auto parsed = toResult([&] {
    const YamlView doc = YamlView::loadFile(path);
    doc.rejectUnknown({"vehicle"});
    return parseVehicle(doc.child("vehicle"));
  });
  if (!parsed) return parsed.error();
  // Cross-field checks (coupling admissible over the steering range, table covers phi_max).
  auto model = VehicleModel::create(*parsed);
  if (!model) return makeError(model.error().code, path + ": " + model.error().message);
  return parsed;
}

}  // namespace bisnav
