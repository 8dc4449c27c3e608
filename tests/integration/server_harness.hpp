#pragma once
// Test harness for bisnavd integration tests: starts the real binary on a loopback port with a
// temporary config/user file, and talks HTTP + WebSocket to it with a Beast client.
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace bisnav::test {

namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Json = nlohmann::json;

struct HttpResult {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;
  Json json() const { return Json::parse(body, nullptr, false); }
};

// What a test may change in the generated bisnavd.yaml.
struct ServerOptions {
  std::string backend_yaml;  // the whole `backend:` block (2-space indented); default: the sim car park
  std::string extra_yaml;    // more top-level blocks under bisnavd: (e.g. "  planner: {...}\n")
};

class Server {
 public:
  // Starts bisnavd with an admin "admin"/"adminpass123" made by --set-password. File descriptors
  // the test opened without CLOEXEC (a CAN socketpair end) are inherited by bisnavd.
  void start(const ServerOptions& opt = {}) {
    dir_ = std::filesystem::temp_directory_path() / ("bisnavd-it-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const std::string root = BISNAV_SOURCE_DIR;
    cfg_ = (dir_ / "bisnavd.yaml").string();
    std::ofstream(cfg_) << "bisnavd:\n  http: {address: 127.0.0.1, port: 0, web_root: " << (dir_ / "no-ui").string()
                        << ", allowed_origins: [http://localhost:8080]}\n"
                        << "  auth: {users_file: " << (dir_ / "users.json").string() << "}\n"
                        << (opt.backend_yaml.empty()
                                ? "  backend: {type: sim, scenario: " + root + "/config/scenarios/carpark_mapping_drive.yaml}\n"
                                : opt.backend_yaml)
                        << opt.extra_yaml
                        << "  maps: {directory: " << (dir_ / "maps").string() << "}\n  log: {level: warn}\n";
    const std::string bin = std::string(BISNAVD_BIN);
    const std::string cmd = "echo adminpass123 | " + bin + " --config " + cfg_ + " --set-password admin >/dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    int out[2];
    ASSERT_EQ(::pipe(out), 0);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::execl(bin.c_str(), bin.c_str(), "--config", cfg_.c_str(), static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    ::close(out[1]);
    FILE* f = ::fdopen(out[0], "r");
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
      std::string s(line);
      const auto p = s.find("127.0.0.1:");
      if (p != std::string::npos) {
        port_ = static_cast<unsigned short>(std::stoi(s.substr(p + 10)));
        break;
      }
    }
    out_ = f;
    ASSERT_NE(port_, 0) << "bisnavd did not report its port";
  }
  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      exit_status_ = st;
      pid_ = -1;
    }
    if (out_) std::fclose(out_), out_ = nullptr;
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  unsigned short port() const { return port_; }
  int exitStatus() const { return exit_status_; }

  HttpResult request(bhttp::verb method, const std::string& target, const std::string& body = {},
                     const std::map<std::string, std::string>& headers = {}) const {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    bhttp::request<bhttp::string_body> req{method, target, 11};
    req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(port_));
    for (const auto& [k, v] : headers) req.set(k, v);
    if (!body.empty() && headers.count("Content-Type") == 0) req.set(bhttp::field::content_type, "application/json");
    req.body() = body;
    req.prepare_payload();
    bhttp::write(stream, req);
    return readResponse(stream);
  }
  // Sends raw bytes and reads one response (for framing attacks).
  HttpResult raw(const std::string& bytes) const {
    net::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
    net::write(stream.socket(), net::buffer(bytes));
    return readResponse(stream);
  }

 private:
  static HttpResult readResponse(beast::tcp_stream& stream) {
    beast::flat_buffer buf;
    bhttp::response_parser<bhttp::string_body> p;
    p.body_limit(64u << 20);
    beast::error_code ec;
    bhttp::read(stream, buf, p, ec);
    HttpResult r;
    if (ec) return r;
    r.status = static_cast<int>(p.get().result_int());
    r.body = p.get().body();
    for (const auto& f : p.get()) r.headers[std::string(f.name_string())] = std::string(f.value());
    return r;
  }

  std::filesystem::path dir_;
  std::string cfg_;
  pid_t pid_ = -1;
  FILE* out_ = nullptr;
  unsigned short port_ = 0;
  int exit_status_ = -1;
};

// A blocking WebSocket client of /api/v1/ws with a bearer token.
struct WsConn {
  net::io_context ioc;
  beast::websocket::stream<beast::tcp_stream> ws{ioc};
  bool connect(unsigned short port, const std::string& token) {
    beast::error_code ec;
    beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port), ec);
    if (ec) return false;
    ws.set_option(beast::websocket::stream_base::decorator(
        [token](beast::websocket::request_type& req) { req.set("Authorization", "Bearer " + token); }));
    ws.handshake("127.0.0.1:" + std::to_string(port), "/api/v1/ws", ec);
    return !ec;
  }
  // The next message, or null after `timeout_s` without one.
  Json read(double timeout_s = 3.0) {
    beast::flat_buffer b;
    beast::error_code ec;
    beast::get_lowest_layer(ws).expires_after(std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
    ws.read(b, ec);
    if (ec) return nullptr;
    return Json::parse(beast::buffers_to_string(b.data()), nullptr, false);
  }
  void send(const Json& j) { ws.write(net::buffer(j.dump())); }
};

// Logs in as the harness admin and makes a bearer token with `role`.
inline std::string makeToken(const Server& server, const std::string& role) {
  auto login = server.request(bhttp::verb::post, "/api/v1/auth/login", R"({"username":"admin","password":"adminpass123"})");
  if (login.status != 200) return {};
  const std::string cookie = login.headers["Set-Cookie"].substr(0, login.headers["Set-Cookie"].find(';'));
  const std::string csrf = login.json()["csrfToken"].get<std::string>();
  auto r = server.request(bhttp::verb::post, "/api/v1/tokens", Json{{"name", "t-" + role}, {"role", role}}.dump(),
                          {{"Cookie", cookie}, {"X-CSRF-Token", csrf}});
  return r.status == 201 ? r.json()["token"].get<std::string>() : std::string();
}

}  // namespace bisnav::test
