#include "server/runtime/scenario_config.hpp"

#include <filesystem>
#include <memory>

#include "server/runtime/vehicle_config.hpp"
#include "server/runtime/world_config.hpp"

namespace bisnav {
namespace {

// `laser` (the vehicle's own mount), or with_mount a second laser: the same keys plus its mount
// {x, y, yaw_deg} in the vehicle's R frame (required).
void parseLaser(const YamlView& l, sim::LaserConfig* c, bool with_mount = false) {
  l.rejectUnknown({"beams", "fov_deg", "range_min", "range_max", "period", "range_sigma", "intensity_sigma",
                   "motion_distortion", "sweep_time", "mount"});
  if (!with_mount && l.has("mount"))
    l.fail("mount", "only rear_laser takes a mount (the front laser's is the vehicle file's)");
  if (with_mount) {
    const YamlView m = l.child("mount");
    m.rejectUnknown({"x", "y", "yaw_deg"});
    c->vehicle_from_laser = Pose2{m.number("x", -20.0, 20.0), m.number("y", -20.0, 20.0), rad(m.number("yaw_deg", -360.0, 360.0))};
  }
  c->beams = l.integer("beams", 361, 2, 10000);
  c->fov = rad(l.number("fov_deg", 180.0, 1.0, 360.0));
  c->range_min = l.number("range_min", 0.05, 0.0, 10.0);
  c->range_max = l.number("range_max", 50.0, 0.5, 500.0);
  if (c->range_min >= c->range_max) l.fail("range_min", "must be below range_max");
  c->period = l.number("period", 0.14, 0.005, 10.0);
  c->range_sigma = l.number("range_sigma", 0.01, 0.0, 5.0);
  c->intensity_sigma = l.number("intensity_sigma", 0.02, 0.0, 1.0);
  c->motion_distortion = l.boolean("motion_distortion", false);
  c->sweep_time = l.number("sweep_time", 0.0, 0.0, c->period);
}

void parseOdometry(const YamlView& o, sim::OdometryNoiseConfig* c) {
  o.rejectUnknown({"wheel_speed_sigma", "scale_left", "scale_right", "steer_offset_deg", "steer_sigma_deg"});
  c->wheel_speed_sigma = o.number("wheel_speed_sigma", 0.01, 0.0, 5.0);
  c->scale_left = o.number("scale_left", 1.0, 0.5, 1.5);
  c->scale_right = o.number("scale_right", 1.0, 0.5, 1.5);
  c->steer_offset = rad(o.number("steer_offset_deg", 0.0, -10.0, 10.0));
  c->steer_sigma = rad(o.number("steer_sigma_deg", 0.1, 0.0, 10.0));
}

void parseActuators(const YamlView& a, sim::ActuatorConfig* c) {
  a.rejectUnknown({"speed_tau", "steer_tau", "slip_sigma"});
  c->speed_tau = a.number("speed_tau", 0.3, 0.0, 10.0);
  c->steer_tau = a.number("steer_tau", 0.1, 0.0, 10.0);
  c->slip_sigma = a.number("slip_sigma", 0.0, 0.0, 0.5);
}

Vec2 xy(const YamlView& v, std::string_view key) {
  const auto p = v.list(key);
  if (p.size() != 2) v.fail(key, "must be [x, y]");
  return {p[0].asNumber(), p[1].asNumber()};
}

ScenarioConfig parse(const YamlView& doc, const std::string& path) {
  doc.rejectUnknown({"scenario"});
  const YamlView s = doc.child("scenario");
  s.rejectUnknown({"name", "world", "vehicle", "seed", "duration", "control_period", "start", "stop_on_collision", "laser",
                   "rear_laser", "odometry", "actuators", "pedestrians", "driver"});
  ScenarioConfig c;
  c.file = path;
  c.dir = std::filesystem::path(path).parent_path().string();
  c.name = s.string("name", std::filesystem::path(path).stem().string());
  c.world_file = resolvePath(c.dir, s.string("world"));
  c.vehicle_file = resolvePath(c.dir, s.string("vehicle"));
  c.sim.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0, 2000000000));
  c.duration = s.number("duration", 600.0, 0.1, 1e6);
  c.control_period = s.number("control_period", 0.05, 0.001, 1.0);
  c.stop_on_collision = s.boolean("stop_on_collision", false);

  auto world = loadWorldFile(c.world_file);
  if (!world) s.fail("world", world.error().message);
  c.world = std::move(*world);
  auto vehicle = loadVehicleFile(c.vehicle_file);
  if (!vehicle) s.fail("vehicle", vehicle.error().message);
  c.vehicle = std::move(*vehicle);

  const YamlView st = s.child("start");
  st.rejectUnknown({"x", "y", "theta_deg", "phi_deg"});
  c.sim.initial.x = st.number("x", -1e5, 1e5);
  c.sim.initial.y = st.number("y", -1e5, 1e5);
  c.sim.initial.theta = rad(st.number("theta_deg", 0.0, -360.0, 360.0));
  c.sim.initial.phi = rad(st.number("phi_deg", 0.0, -60.0, 60.0));
  if (auto l = s.optional("laser")) parseLaser(*l, &c.sim.laser);
  if (auto l = s.optional("rear_laser")) parseLaser(*l, &c.sim.rear_laser.emplace(), true);
  if (auto o = s.optional("odometry")) parseOdometry(*o, &c.sim.odometry);
  if (auto a = s.optional("actuators")) parseActuators(*a, &c.sim.actuators);

  if (auto peds = s.optional("pedestrians")) {
    peds->rejectUnknown({"replay", "social", "scripted"});
    if (auto rs = peds->optional("replay")) {
      for (const auto& r : rs->items()) {
        r.rejectUnknown({"format", "file", "seconds_per_frame", "fps", "offset", "rotation_deg", "time_offset",
                         "time_scale", "radius", "loop", "walk_in_s", "walk_out_s", "spawn_clearance_m"});
        ReplaySourceConfig rc;
        rc.format = r.oneOf("format", "eth_ucy", {"eth_ucy", "vci_csv"});
        rc.file = resolvePath(c.dir, r.string("file"));
        rc.placement.offset = r.has("offset") ? xy(r, "offset") : Vec2::Zero();
        rc.placement.rotation = rad(r.number("rotation_deg", 0.0, -360.0, 360.0));
        rc.placement.time_offset = r.number("time_offset", 0.0, -1e6, 1e6);
        rc.placement.time_scale = r.number("time_scale", 1.0, 0.01, 100.0);
        rc.placement.radius = r.number("radius", 0.25, 0.05, 2.0);
        rc.placement.loop = r.boolean("loop", false);
        rc.placement.walk_in_s = r.number("walk_in_s", 0.0, 0.0, 60.0);  // 0 = appear at the first sample
        rc.placement.walk_out_s = r.number("walk_out_s", 0.0, 0.0, 60.0);
        rc.placement.spawn_clearance_m = r.number("spawn_clearance_m", 0.0, 0.0, 100.0);  // 0 = off
        Result<sim::TrajectorySet> set = rc.format == "eth_ucy"
                                             ? sim::loadEthUcy(rc.file, r.number("seconds_per_frame", 1e-4, 10.0))
                                             : sim::loadVciCsv(rc.file, r.number("fps", 0.1, 1000.0));
        if (!set) r.fail("file", set.error().message);
        rc.trajectories = std::make_shared<const sim::TrajectorySet>(std::move(*set));
        c.replays.push_back(std::move(rc));
      }
    }
    if (auto ss = peds->optional("social")) {
      int k = 0;
      for (const auto& g : ss->items()) {
        g.rejectUnknown({"count", "region", "speed", "speed_sigma", "aggressive_fraction", "radius", "cross_ahead",
                         "tau", "stuck_s"});
        sim::SocialForceConfig sf;
        sf.count = g.integer("count", 10, 0, 10000);
        const auto region = g.numbers("region");
        if (region.size() != 4 || !(region[0] < region[2] && region[1] < region[3]))
          g.fail("region", "must be [xmin, ymin, xmax, ymax] with min < max");
        sf.region_min = Vec2(region[0], region[1]);
        sf.region_max = Vec2(region[2], region[3]);
        sf.speed = g.number("speed", 1.3, 0.1, 3.0);
        sf.speed_sigma = g.number("speed_sigma", 0.2, 0.0, 1.0);
        sf.aggressive_fraction = g.number("aggressive_fraction", 0.0, 0.0, 1.0);
        sf.radius = g.number("radius", 0.25, 0.05, 2.0);
        sf.cross_ahead = g.number("cross_ahead", 5.0, 0.5, 50.0);
        sf.tau = g.number("tau", 0.5, 0.05, 5.0);
        sf.stuck_s = g.number("stuck_s", 3.0, 0.0, 600.0);  // patience; 0 = never give a goal up
        sf.id_base = 100000 * (k + 1);
        c.social.push_back(sf);
        ++k;
      }
    }
  }
  if (auto sp = s.optional("pedestrians"); sp && sp->has("scripted")) {
    for (const auto& g : sp->list("scripted")) {
      g.rejectUnknown({"start", "waypoints", "speed", "radius", "trigger"});
      sim::ScriptedPedestrianConfig pc;
      pc.start = xy(g, "start");
      pc.trigger_within = -1.0;  // no trigger block: walks from t = 0
      for (const auto& w : g.list("waypoints")) {
        const auto n = w.items();
        if (n.size() != 2 && n.size() != 3) g.fail("waypoints", "each waypoint must be [x, y] or [x, y, wait_s]");
        const double wait = n.size() == 3 ? n[2].asNumber() : 0.0;
        if (!(wait >= 0.0 && wait <= 3600.0)) g.fail("waypoints", "wait_s must be in [0, 3600]");
        pc.waypoints.push_back({Vec2(n[0].asNumber(), n[1].asNumber()), wait});
      }
      pc.speed = g.number("speed", 1.3, 0.1, 3.0);
      pc.radius = g.number("radius", 0.25, 0.05, 2.0);
      if (auto tr = g.optional("trigger")) {
        tr->rejectUnknown({"point", "within", "not_before"});
        pc.trigger_point = tr->has("point") ? xy(*tr, "point") : (pc.waypoints.empty() ? pc.start : pc.waypoints[0].p);
        pc.trigger_within = tr->number("within", 5.0, -1.0, 1000.0);
        pc.not_before = tr->number("not_before", 0.0, 0.0, 1e6);
      }
      c.scripted.push_back(std::move(pc));
    }
  }
  const YamlView d = s.child("driver");
  c.driver_type = d.string("type");
  c.driver = d;
  return c;
}

}  // namespace

std::string resolvePath(const std::string& dir, const std::string& p) {
  const std::filesystem::path fp(p);
  if (fp.is_absolute() || dir.empty()) return p;
  return (std::filesystem::path(dir) / fp).lexically_normal().string();
}

Result<ScenarioConfig> loadScenarioFile(const std::string& path) {
  return toResult([&] { return parse(YamlView::loadFile(path), path); });
}

Status addScenarioPedestrians(const ScenarioConfig& sc, const sim::World& world, std::uint64_t seed,
                              sim::Simulation* simulation) {
  // The scenario runner's stream mixing (splitmix-style), so crowd k sees the seed it always had.
  const auto mix = [](std::uint64_t s, std::uint64_t stream) {
    std::uint64_t z = s * 0x9E3779B97F4A7C15ull + 0xD1B54A32D192ED03ull * (stream + 7);
    z = (z ^ (z >> 31)) * 0xBF58476D1CE4E5B9ull;
    return z ^ (z >> 29);
  };
  for (std::size_t k = 0; k < sc.replays.size(); ++k)
    simulation->addPedestrians(std::make_unique<sim::ReplayCrowd>(sc.replays[k].trajectories, sc.replays[k].placement,
                                                                  10000000 * static_cast<int>(k + 1)));
  for (std::size_t k = 0; k < sc.social.size(); ++k)
    simulation->addPedestrians(std::make_unique<sim::SocialForceCrowd>(sc.social[k], world, mix(seed, 100 + k)));
  if (!sc.scripted.empty()) {
    if (auto st = sim::ScriptedPedestrians::validateAgainst(sc.scripted, world); !st)
      return makeError(ErrorCode::kInvalidArgument, sc.file + ": pedestrians.scripted: " + st.error().message);
    simulation->addPedestrians(std::make_unique<sim::ScriptedPedestrians>(sc.scripted, 900000000));
  }
  return okStatus();
}

}  // namespace bisnav
