// bisnavd — the onboard server: bisnavd [--config FILE] [--port N] [--check-config]
//                                        [--set-password USER [--role ROLE]]
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "server/runtime/app.hpp"
#include "server/runtime/server_config.hpp"

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: bisnavd [--config FILE] [--port N] [--check-config] [--set-password USER [--role ROLE]]\n"
               "  --config FILE        server configuration (default config/bisnavd.yaml)\n"
               "  --port N             override bisnavd.http.port (0 = any free port)\n"
               "  --check-config       validate the configuration (and the scenario it names) and exit\n"
               "  --set-password USER  read a password from stdin and store its Argon2id hash (role default admin)\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::string config = "config/bisnavd.yaml";
  if (!std::filesystem::exists(config)) config = std::string(BISNAV_SOURCE_DIR) + "/config/bisnavd.yaml";
  bool check = false;
  std::string set_user, role = "admin";
  int port = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto need = [&](const char* what) -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bisnavd: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--config") config = need("--config");
    else if (a == "--check-config") check = true;
    else if (a == "--set-password") set_user = need("--set-password");
    else if (a == "--role") role = need("--role");
    else if (a == "--port") {
      const std::string v = need("--port");
      char* end = nullptr;
      const long p = std::strtol(v.c_str(), &end, 10);
      if (!end || *end || p < 0 || p > 65535) {
        std::fprintf(stderr, "bisnavd: --port '%s' is not in [0, 65535]\n", v.c_str());
        return 2;
      }
      port = static_cast<int>(p);
    } else if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--version") {
      std::printf("bisnavd %s\n", BISNAV_VERSION);
      return 0;
    } else {
      std::fprintf(stderr, "bisnavd: unknown argument '%s'\n", a.c_str());
      usage(stderr);
      return 2;
    }
  }
  auto cfg = bisnav::loadServerConfig(config);
  if (!cfg) {
    std::fprintf(stderr, "bisnavd: %s\n", cfg.error().toString().c_str());
    return 1;
  }
  if (port >= 0) cfg->port = port;
  spdlog::set_level(spdlog::level::from_str(cfg->log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ [%n] %v");
  if (!set_user.empty()) return bisnav::setPasswordCommand(*cfg, set_user, role);
  auto app = bisnav::App::create(*cfg);
  if (!app) {
    std::fprintf(stderr, "bisnavd: %s\n", app.error().toString().c_str());
    return 1;
  }
  if (check) {
    std::printf("bisnavd: configuration %s is valid\n", config.c_str());
    return 0;
  }
  try {
    return (*app)->run();
  } catch (const std::exception& e) {
    spdlog::critical("bisnavd: {}", e.what());
    return 1;
  }
}
