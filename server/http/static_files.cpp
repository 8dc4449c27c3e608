#include "server/http/static_files.hpp"

#include <sodium.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace bisnav::http {
namespace {

constexpr std::string_view kPlaceholder = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>bisnav</title></head>
<body style="font-family:sans-serif;max-width:40em;margin:3em auto">
<h1>bisnav</h1>
<p>bisnavd is running, but the web UI was not built, so there is nothing to show here.</p>
<p>Build it with <code>cmake -DBISNAV_WEB=ON</code> (or <code>npm run build</code> in <code>web/</code>)
and restart bisnavd. The API answers under <a href="/api/v1/health">/api/v1/health</a>;
its description is <a href="/api/v1/openapi.json">/api/v1/openapi.json</a>.</p>
</body></html>
)";

bool safeRelPath(std::string_view p) {
  if (p.empty() || p.size() > 200 || p.front() == '/') return false;
  if (p.find("..") != std::string_view::npos || p.find("//") != std::string_view::npos) return false;
  for (char c : p) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' ||
                    c == '.' || c == '_' || c == '-' || c == '@' || c == '+';
    if (!ok) return false;
  }
  return true;
}

bool spaRoute(std::string_view p) {
  if (p.size() > 200) return false;
  for (char c : p) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '/' ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return p.find("//") == std::string_view::npos;
}

std::string etagOf(const std::string& body) {
  unsigned char h[16];
  crypto_generichash(h, sizeof h, reinterpret_cast<const unsigned char*>(body.data()), body.size(), nullptr, 0);
  char hex[33];
  sodium_bin2hex(hex, sizeof hex, h, sizeof h);
  return "\"" + std::string(hex) + "\"";
}

}  // namespace

std::string_view mimeType(std::string_view path) {
  const auto dot = path.rfind('.');
  if (dot == std::string_view::npos) return "application/octet-stream";
  const std::string_view ext = path.substr(dot + 1);
  struct M {
    std::string_view ext, mime;
  };
  static constexpr M kTable[] = {
      {"html", "text/html; charset=utf-8"},   {"htm", "text/html; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"}, {"mjs", "text/javascript; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},     {"json", "application/json"},
      {"map", "application/json"},            {"webmanifest", "application/manifest+json"},
      {"svg", "image/svg+xml"},               {"png", "image/png"},
      {"jpg", "image/jpeg"},                  {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},                   {"webp", "image/webp"},
      {"ico", "image/vnd.microsoft.icon"},    {"woff", "font/woff"},
      {"woff2", "font/woff2"},                {"ttf", "font/ttf"},
      {"txt", "text/plain; charset=utf-8"},   {"wasm", "application/wasm"},
      {"pgm", "image/x-portable-graymap"},    {"yaml", "application/yaml"},
  };
  for (const auto& m : kTable) {
    if (m.ext == ext) return m.mime;
  }
  return "application/octet-stream";
}

StaticFiles StaticFiles::load(const std::string& root, std::size_t max_total) {
  namespace fs = std::filesystem;
  StaticFiles s;
  s.source_ = "none";
  std::error_code ec;
  if (root.empty() || !fs::is_directory(root, ec)) {
    spdlog::warn("static: web root '{}' not found: serving the placeholder page", root);
    return s;
  }
  std::vector<std::string> list;
  const fs::path manifest = fs::path(root) / "bisnav-manifest.txt";
  if (fs::exists(manifest, ec)) {
    std::ifstream in(manifest);
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (!line.empty() && line.front() != '#') list.push_back(line);
    }
    s.source_ = "manifest";
  } else {
    for (auto it = fs::recursive_directory_iterator(root, fs::directory_options::none, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (it->is_regular_file(ec) && !it->is_symlink(ec)) list.push_back(fs::relative(it->path(), root, ec).generic_string());
    }
    s.source_ = "walk";
  }
  std::size_t total = 0;
  for (const auto& rel : list) {
    if (!safeRelPath(rel)) {
      spdlog::warn("static: skipping unsafe path '{}'", rel);
      continue;
    }
    std::ifstream in(fs::path(root) / rel, std::ios::binary);
    if (!in) {
      spdlog::warn("static: cannot read '{}' listed in the manifest", rel);
      continue;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    File f;
    f.body = ss.str();
    total += f.body.size();
    if (total > max_total) {
      spdlog::error("static: UI larger than {} bytes, ignoring '{}' and the rest", max_total, rel);
      break;
    }
    f.mime = std::string(mimeType(rel));
    f.etag = etagOf(f.body);
    f.immutable = rel.rfind("assets/", 0) == 0;
    s.files_.emplace("/" + rel, std::move(f));
  }
  spdlog::info("static: {} files ({} bytes) from {} ({})", s.files_.size(), total, root, s.source_);
  return s;
}

const StaticFiles::File* StaticFiles::find(std::string_view url_path) const {
  auto it = files_.find(url_path);
  return it == files_.end() ? nullptr : &it->second;
}

Response StaticFiles::respond(const Request& req, std::string_view url_path) const {
  const File* f = nullptr;
  if (url_path == "/") url_path = "/index.html";
  f = find(url_path);
  if (!f && spaRoute(url_path)) f = find("/index.html");
  if (!f && (url_path == "/index.html" || spaRoute(url_path)) && !hasUi()) {
    Response res{beast_http::status::ok, req.version()};
    res.set(beast_http::field::content_type, "text/html; charset=utf-8");
    res.set(beast_http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = std::string(kPlaceholder);
    res.prepare_payload();
    return res;
  }
  if (!f) {
    return errorResponse(req.version(), req.keep_alive(), makeError(ErrorCode::kNotFound, "no such file"));
  }
  const auto inm = req.find(beast_http::field::if_none_match);
  Response res{beast_http::status::ok, req.version()};
  res.keep_alive(req.keep_alive());
  res.set(beast_http::field::etag, f->etag);
  res.set(beast_http::field::cache_control, f->immutable ? "public, max-age=31536000, immutable" : "no-cache");
  res.set("X-Content-Type-Options", "nosniff");
  if (inm != req.end() && inm->value() == f->etag) {
    res.result(beast_http::status::not_modified);
    return res;
  }
  res.set(beast_http::field::content_type, f->mime);
  if (req.method() == beast_http::verb::head) {
    res.content_length(f->body.size());
  } else {
    res.body() = f->body;
    res.prepare_payload();
  }
  return res;
}

}  // namespace bisnav::http
