#include "server/runtime/server_config.hpp"

#include <filesystem>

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
                        "upload_limit_mb", "ws_queue", "allowed_origins"});
      c.address = h->string("address", c.address);
      c.port = h->integer("port", c.port, 0, 65535);
      c.web_root = resolve(dir, h->string("web_root", "../web/dist"));
      c.max_connections = h->integer("max_connections", c.max_connections, 1, 10000);
      c.read_timeout_s = h->integer("read_timeout_s", c.read_timeout_s, 1, 600);
      c.idle_timeout_s = h->integer("idle_timeout_s", c.idle_timeout_s, 1, 3600);
      c.upload_limit_mb = h->integer("upload_limit_mb", c.upload_limit_mb, 1, 1024);
      c.ws_queue = h->integer("ws_queue", c.ws_queue, 2, 1024);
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
      k->rejectUnknown({"period_s", "teleop_deadman_s"});
      c.control_period_s = k->number("period_s", c.control_period_s, 0.005, 0.5);
      c.teleop_deadman_s = k->number("teleop_deadman_s", c.teleop_deadman_s, 0.05, 2.0);
    }
    const YamlView be = b.child("backend");
    be.rejectUnknown({"type", "scenario"});
    c.backend = be.oneOf("type", "sim", {"sim"});
    c.scenario_file = resolve(dir, be.string("scenario"));
    if (auto m = b.optional("maps")) {
      m->rejectUnknown({"directory"});
      c.maps_dir = resolve(dir, m->string("directory", "../var/bisnavd/maps"));
    } else {
      c.maps_dir = resolve(dir, "../var/bisnavd/maps");
    }
    if (auto p = b.optional("planner")) {
      p->rejectUnknown({"budget_s"});
      c.planner_budget_s = p->number("budget_s", c.planner_budget_s, 0.05, 60.0);
    }
    if (auto l = b.optional("log")) {
      l->rejectUnknown({"level"});
      c.log_level = l->oneOf("level", "info", {"trace", "debug", "info", "warn", "error"});
    }
    return c;
  });
}

}  // namespace bisnav
