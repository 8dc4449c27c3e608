#pragma once
// The UI's static files (web/dist, built by vite), served from a table fixed at start-up: the
// list comes from <root>/bisnav-manifest.txt (one relative path per line, written at build/install
// time) or, if absent, from one walk of <root> when load() runs. Contents are read into memory
// then; a request path is only ever a key into the table and never reaches the file system.
// Without a built UI, "/" answers a placeholder page that says so.
// Caching: "/assets/*" (content-hashed names) immutable for a year; others no-cache + ETag.
// Thread-safety: load() once at start-up; lookups afterwards are read-only.
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "server/http/http_types.hpp"

namespace bisnav::http {

class StaticFiles {
 public:
  struct File {
    std::string body;
    std::string mime;
    std::string etag;
    bool immutable = false;
  };

  // Loads the table. Missing root -> empty table (placeholder page). Files above max_total bytes
  // in total or individual paths with unsafe characters are skipped with a warning.
  static StaticFiles load(const std::string& root, std::size_t max_total = 64u << 20);

  std::size_t size() const { return files_.size(); }
  bool hasUi() const { return files_.count("/index.html") != 0; }
  const File* find(std::string_view url_path) const;
  // The answer for GET/HEAD of url_path (404 JSON when unknown; SPA fallback to index.html for
  // extension-less paths made only of [A-Za-z0-9/_-]).
  Response respond(const Request& req, std::string_view url_path) const;
  std::string source() const { return source_; }

 private:
  std::map<std::string, File, std::less<>> files_;
  std::string source_;  // "manifest", "walk", "none"
};

std::string_view mimeType(std::string_view path);

}  // namespace bisnav::http
