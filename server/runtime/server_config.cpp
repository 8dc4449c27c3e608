#include "server/runtime/server_config.hpp"

#include <filesystem>

#include "navigation/core/angle.hpp"
#include "server/runtime/yaml_view.hpp"

namespace bisnav {

namespace {
std::string resolve(const std::string& dir, const std::string& p) {
  if (p.empty()) return p;
  const std::filesystem::path q(p);
  return q.is_absolute() ? p : (std::filesystem::path(dir) / q).lexically_normal().string();
}
}  // namespace

Result<ServerConfig> loadServerConfig(const std::string& path) {
  return toResult([&] {
    ServerConfig c;
    c.file = path;
    const std::string dir = std::filesystem::path(path).parent_path().string();
    const YamlView root = YamlView::loadFile(path);
    root.rejectUnknown({"bisnavd"});
    const YamlView b = root.child("bisnavd");
    b.rejectUnknown({"http", "auth", "control", "backend", "maps", "planner", "log"});
    if (auto h = b.optional("http")) {
      h->rejectUnknown({"address", "port", "web_root", "max_connections", "read_timeout_s", "idle_timeout_s",
                        "upload_limit_mb", "ws_queue", "allowed_origins", "nice"});
      c.address = h->string("address", c.address);
      c.port = h->integer("port", c.port, 0, 65535);
      c.web_root = resolve(dir, h->string("web_root", "../web/dist"));
      c.max_connections = h->integer("max_connections", c.max_connections, 1, 10000);
      c.read_timeout_s = h->integer("read_timeout_s", c.read_timeout_s, 1, 600);
      c.idle_timeout_s = h->integer("idle_timeout_s", c.idle_timeout_s, 1, 3600);
      c.upload_limit_mb = h->integer("upload_limit_mb", c.upload_limit_mb, 1, 1024);
      c.ws_queue = h->integer("ws_queue", c.ws_queue, 2, 1024);
      c.io_nice = h->integer("nice", c.io_nice, 0, 19);
      if (h->has("allowed_origins")) {
        for (const auto& o : h->list("allowed_origins")) c.allowed_origins.push_back(o.node().as<std::string>());
      }
    } else {
      c.web_root = resolve(dir, "../web/dist");
    }
    if (auto a = b.optional("auth")) {
      a->rejectUnknown({"users_file", "session_ttl_h", "login_max_failures", "login_window_s"});
      c.users_file = resolve(dir, a->string("users_file", "../var/bisnavd/users.json"));
      c.session_ttl_h = a->number("session_ttl_h", c.session_ttl_h, 0.01, 720.0);
      c.login_max_failures = a->integer("login_max_failures", c.login_max_failures, 1, 1000);
      c.login_window_s = a->integer("login_window_s", c.login_window_s, 1, 86400);
    } else {
      c.users_file = resolve(dir, "../var/bisnavd/users.json");
    }
    if (auto k = b.optional("control")) {
      k->rejectUnknown({"period_s", "teleop_deadman_s", "realtime_priority", "actuator_lag", "static_relief", "crowd_detour", "crowd_creep",
                        "crowd_reverse_speed"});
      c.control_period_s = k->number("period_s", c.control_period_s, 0.005, 0.5);
      c.teleop_deadman_s = k->number("teleop_deadman_s", c.teleop_deadman_s, 0.05, 2.0);
      c.control_rt_priority = k->integer("realtime_priority", c.control_rt_priority, 0, 99);
      if (auto l = k->optional("actuator_lag")) {
        l->rejectUnknown({"steer_s", "speed_s"});
        if (l->has("steer_s")) c.steer_lag_s = l->number("steer_s", 0.0, 0.0, 2.0);
        if (l->has("speed_s")) c.speed_lag_s = l->number("speed_s", 0.0, 0.0, 2.0);
      }
      c.static_relief = k->boolean("static_relief", c.static_relief);
      c.crowd_detour = k->boolean("crowd_detour", c.crowd_detour);
      c.crowd_creep = k->boolean("crowd_creep", c.crowd_creep);
      c.crowd_reverse_speed = k->number("crowd_reverse_speed", c.crowd_reverse_speed, 0.0, 2.0);
    }
    const YamlView be = b.child("backend");
    be.rejectUnknown({"type", "vehicle", "laser", "scenario", "can", "sick", "sick_rear"});
    if (be.has("type") && (be.has("vehicle") || be.has("laser"))) {
      be.fail("type", "give either the legacy type: sim or vehicle/laser, not both");
    }
    (void)be.oneOf("type", "sim", {"sim"});
    c.vehicle = be.oneOf("vehicle", "sim", {"sim", "can"});
    c.laser = be.oneOf("laser", "sim", {"sim", "sick"});
    if (c.vehicle == "can" && c.laser == "sim") {
      be.fail("laser", "laser: sim needs vehicle: sim (the simulated laser sees the simulated world); use laser: sick");
    }
    c.backend = c.vehicle == c.laser ? c.vehicle : c.vehicle + "+" + c.laser;
    c.scenario_file = resolve(dir, be.string("scenario"));
    if (auto k = be.optional("can")) {
      k->rejectUnknown({"interface", "fd", "wheels_timeout_s", "status_timeout_s"});
      if (k->has("interface") && k->has("fd")) k->fail("fd", "give either interface (PF_CAN socket) or fd (inherited socket), not both");
      c.can_interface = k->string("interface", c.can_interface);
      if (c.can_interface.empty() || c.can_interface.size() > 15) k->fail("interface", "must be 1..15 characters (an IFNAMSIZ name)");
      c.can_fd = k->integer("fd", -1, 0, 1023);
      c.can_wheels_timeout_s = k->number("wheels_timeout_s", c.can_wheels_timeout_s, 0.02, 2.0);
      c.can_status_timeout_s = k->number("status_timeout_s", c.can_status_timeout_s, 0.1, 5.0);
    }
    if (auto k = be.optional("sick")) {
      k->rejectUnknown({"host", "port", "scan_timeout_s"});
      c.sick_host = k->string("host", c.sick_host);
      if (c.sick_host.empty()) k->fail("host", "must not be empty");
      c.sick_port = k->integer("port", c.sick_port, 1, 65535);
      c.laser_timeout_s = k->number("scan_timeout_s", c.laser_timeout_s, 0.05, 5.0);
    } else if (c.laser == "sick") {
      be.fail("sick", "laser: sick needs a sick: {host, port} block");
    }
    if (auto k = be.optional("sick_rear")) {
      if (c.laser != "sick")
        k->fail("host", "sick_rear needs laser: sick (the simulated car's second laser is the scenario's rear_laser)");
      k->rejectUnknown({"host", "port", "mount"});
      c.sick_rear = true;
      c.sick_rear_host = k->string("host");
      if (c.sick_rear_host.empty()) k->fail("host", "must not be empty");
      c.sick_rear_port = k->integer("port", c.sick_rear_port, 1, 65535);
      if (c.sick_rear_host == c.sick_host && c.sick_rear_port == c.sick_port)
        k->fail("port", "is the front scanner's host and port: give the rear scanner's own");
      const YamlView m = k->child("mount");
      m.rejectUnknown({"x", "y", "yaw_deg"});
      c.sick_rear_mount_x = m.number("x", -20.0, 20.0);
      c.sick_rear_mount_y = m.number("y", -20.0, 20.0);
      c.sick_rear_mount_yaw = rad(m.number("yaw_deg", -360.0, 360.0));
    }
    if (auto m = b.optional("maps")) {
      m->rejectUnknown({"directory"});
      c.maps_dir = resolve(dir, m->string("directory", "../var/bisnavd/maps"));
    } else {
      c.maps_dir = resolve(dir, "../var/bisnavd/maps");
    }
    if (auto p = b.optional("planner")) {
      p->rejectUnknown({"budget_s", "safety_margin_m", "nice", "replan"});
      c.planner_budget_s = p->number("budget_s", c.planner_budget_s, 0.05, 60.0);
      c.planner_safety_margin_m = p->number("safety_margin_m", c.planner_safety_margin_m, 0.0, 2.0);
      c.planner_nice = p->integer("nice", c.planner_nice, 0, 19);
      if (auto r = p->optional("replan")) {
        r->rejectUnknown({"enabled", "frozen_timeout_s", "blocked_timeout_s", "blocked_people_timeout_s", "deviation_max_m",
                          "end_timeout_s", "cooldown_s", "people_margin_m", "max_reverse_m",
                          "forward_search_iterations"});
        auto& o = c.replan;
        c.replan_enabled = r->boolean("enabled", true);
        o.frozen_timeout_s = r->number("frozen_timeout_s", o.frozen_timeout_s, 0.5, 600.0);
        o.blocked_timeout_s = r->number("blocked_timeout_s", o.blocked_timeout_s, 0.5, 600.0);
        o.blocked_people_timeout_s = r->number("blocked_people_timeout_s", o.blocked_people_timeout_s, 0.5, 600.0);
        o.deviation_max = r->number("deviation_max_m", o.deviation_max, 0.01, 100.0);
        o.end_timeout_s = r->number("end_timeout_s", o.end_timeout_s, 0.1, 600.0);
        o.cooldown_s = r->number("cooldown_s", o.cooldown_s, 0.5, 600.0);
        c.replan_people_margin_m = r->number("people_margin_m", c.replan_people_margin_m, 0.0, 3.0);
        c.replan_max_reverse_m = r->number("max_reverse_m", c.replan_max_reverse_m, 0.0, 1000.0);
        c.replan_forward_search_iterations =
            r->integer("forward_search_iterations", static_cast<int>(c.replan_forward_search_iterations), 0, 5000000);
      }
    }
    if (auto l = b.optional("log")) {
      l->rejectUnknown({"level"});
      c.log_level = l->oneOf("level", "info", {"trace", "debug", "info", "warn", "error"});
    }
    return c;
  });
}

}  // namespace bisnav
