// Map files and the map directory (see map_store.hpp).
#include "server/runtime/map_store.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "server/runtime/grid_io.hpp"

namespace bisnav {
namespace fs = std::filesystem;
namespace {

constexpr const char* kMagic = "bisnav map v";

std::string sha256Hex(const std::string& header, const std::vector<std::uint8_t>& payload) {
  if (sodium_init() < 0) return "";
  crypto_hash_sha256_state st;
  crypto_hash_sha256_init(&st);
  crypto_hash_sha256_update(&st, reinterpret_cast<const unsigned char*>(header.data()), header.size());
  crypto_hash_sha256_update(&st, payload.data(), payload.size());
  unsigned char out[crypto_hash_sha256_BYTES];
  crypto_hash_sha256_final(&st, out);
  static const char* hex = "0123456789abcdef";
  std::string s = "sha256:";
  for (unsigned char b : out) {
    s += hex[b >> 4];
    s += hex[b & 15];
  }
  return s;
}

std::vector<std::uint8_t> rleEncode(const std::vector<std::uint8_t>& cells) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < cells.size();) {
    std::size_t j = i;
    while (j < cells.size() && cells[j] == cells[i] && j - i < 0xffffffffu) ++j;
    const auto run = static_cast<std::uint32_t>(j - i);
    out.push_back(cells[i]);
    for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(run >> (8 * k)));
    i = j;
  }
  return out;
}

Status ioError(const std::string& what, const std::string& path) {
  return makeError(ErrorCode::kIo, what + ": " + std::strerror(errno), path);
}

Status fsyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return ioError("cannot open directory for fsync", dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) return ioError("fsync of directory failed", dir);
  return okStatus();
}

}  // namespace

bool validMapId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  return std::all_of(id.begin(), id.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'; });
}

std::string isoTimeNowUtc() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::vector<std::uint8_t> encodeMap(StoredMap& m) {
  const GridGeometry& G = m.obstacles.geometry;
  m.meta.resolution = G.resolution;
  m.meta.origin = G.origin;
  m.meta.width = G.width;
  m.meta.height = G.height;
  m.meta.landmarks = m.landmarks.landmarks.size();
  const std::vector<std::uint8_t> payload = rleEncode(m.obstacles.cells);
  nlohmann::json h;
  h["format"] = kMapFormatVersion;
  h["id"] = m.meta.id;
  h["name"] = m.meta.name;
  h["version"] = m.meta.version;
  h["created"] = m.meta.created;
  h["resolution"] = G.resolution;
  h["origin"] = {G.origin.x(), G.origin.y()};
  h["width"] = G.width;
  h["height"] = G.height;
  nlohmann::json lms = nlohmann::json::array();
  for (const auto& l : m.landmarks.landmarks)
    lms.push_back({l.id, l.p.x(), l.p.y(), l.cov(0, 0), l.cov(0, 1), l.cov(1, 1), l.observations});
  h["landmarks"] = lms;
  h["payload_bytes"] = payload.size();
  const std::string unsigned_header = h.dump();
  m.meta.checksum = sha256Hex(unsigned_header, payload);
  h["checksum"] = m.meta.checksum;
  const std::string text = std::string(kMagic) + std::to_string(kMapFormatVersion) + "\n" + h.dump() + "\n";
  std::vector<std::uint8_t> out(text.begin(), text.end());
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

Result<StoredMap> decodeMap(const std::vector<std::uint8_t>& bytes, const std::string& src) {
  auto corrupt = [&](const std::string& msg) -> Result<StoredMap> { return makeError(ErrorCode::kCorrupt, src + ": " + msg, src); };
  const auto nl1 = std::find(bytes.begin(), bytes.end(), '\n');
  if (nl1 == bytes.end()) return corrupt(bytes.empty() ? "empty file" : "no header line (truncated or not a bisnav map)");
  const std::string line1(bytes.begin(), nl1);
  if (line1.rfind(kMagic, 0) != 0) return corrupt("not a bisnav map file (line 1 is not 'bisnav map v1')");
  if (line1 != std::string(kMagic) + std::to_string(kMapFormatVersion))
    return corrupt("unsupported format version '" + line1.substr(std::strlen(kMagic)) + "' (this build reads v" +
                   std::to_string(kMapFormatVersion) + ")");
  const auto nl2 = std::find(nl1 + 1, bytes.end(), '\n');
  if (nl2 == bytes.end()) return corrupt("truncated in the header (line 2)");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(std::string(nl1 + 1, nl2));
  } catch (const std::exception& e) {
    return corrupt(std::string("header (line 2) is not valid JSON: ") + e.what());
  }
  StoredMap m;
  std::uint64_t payload_bytes = 0;
  std::string checksum;
  try {
    if (h.at("format").get<int>() != kMapFormatVersion) return corrupt("header format " + h.at("format").dump() + " != 1");
    m.meta.id = h.at("id").get<std::string>();
    m.meta.name = h.at("name").get<std::string>();
    m.meta.version = h.at("version").get<int>();
    m.meta.created = h.at("created").get<std::string>();
    m.meta.resolution = h.at("resolution").get<double>();
    m.meta.origin = Vec2(h.at("origin").at(0).get<double>(), h.at("origin").at(1).get<double>());
    m.meta.width = h.at("width").get<int>();
    m.meta.height = h.at("height").get<int>();
    payload_bytes = h.at("payload_bytes").get<std::uint64_t>();
    checksum = h.at("checksum").get<std::string>();
    for (const auto& l : h.at("landmarks")) {
      MapLandmark ml;
      ml.id = l.at(0).get<int>();
      ml.p = Vec2(l.at(1).get<double>(), l.at(2).get<double>());
      ml.cov << l.at(3).get<double>(), l.at(4).get<double>(), l.at(4).get<double>(), l.at(5).get<double>();
      ml.observations = l.at(6).get<int>();
      m.landmarks.landmarks.push_back(ml);
    }
  } catch (const std::exception& e) {
    return corrupt(std::string("header key missing or of the wrong type: ") + e.what());
  }
  if (!(m.meta.resolution > 0) || m.meta.width < 0 || m.meta.height < 0)
    return corrupt("header: bad grid geometry (resolution must be > 0, width/height >= 0)");
  const std::size_t have = static_cast<std::size_t>(bytes.end() - (nl2 + 1));
  if (have < payload_bytes)
    return corrupt("truncated: obstacle payload has " + std::to_string(have) + " of " + std::to_string(payload_bytes) + " bytes");
  if (have > payload_bytes) return corrupt("trailing bytes after the obstacle payload");
  const std::vector<std::uint8_t> payload(nl2 + 1, bytes.end());
  h.erase("checksum");
  const std::string computed = sha256Hex(h.dump(), payload);
  if (computed != checksum) return corrupt("checksum mismatch (stored " + checksum + ", computed " + computed + ")");
  m.meta.checksum = checksum;
  m.meta.landmarks = m.landmarks.landmarks.size();
  // RLE decode.
  const std::size_t cells = static_cast<std::size_t>(m.meta.width) * static_cast<std::size_t>(m.meta.height);
  m.obstacles.geometry.width = m.meta.width;
  m.obstacles.geometry.height = m.meta.height;
  m.obstacles.geometry.resolution = m.meta.resolution;
  m.obstacles.geometry.origin = m.meta.origin;
  if (payload.size() % 5 != 0) return corrupt("obstacle payload length is not a multiple of 5");
  m.obstacles.cells.reserve(cells);
  for (std::size_t i = 0; i < payload.size(); i += 5) {
    std::uint32_t run = 0;
    for (int k = 0; k < 4; ++k) run |= static_cast<std::uint32_t>(payload[i + 1 + static_cast<std::size_t>(k)]) << (8 * k);
    if (m.obstacles.cells.size() + run > cells) return corrupt("obstacle payload decodes to more than width*height cells");
    m.obstacles.cells.insert(m.obstacles.cells.end(), run, payload[i]);
  }
  if (m.obstacles.cells.size() != cells)
    return corrupt("obstacle payload decodes to " + std::to_string(m.obstacles.cells.size()) + " cells, expected " + std::to_string(cells));
  return m;
}

Status writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes, const SaveProgress& progress,
                       std::size_t chunk) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::string tmp_name = ".";
  tmp_name.append(target.filename().string()).append(".tmp-").append(std::to_string(::getpid()));
  const std::string tmp = (dir / tmp_name).string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return ioError("cannot create temp file", tmp);
  std::size_t off = 0;
  while (off < bytes.size()) {
    const std::size_t n = std::min(chunk, bytes.size() - off);
    const ssize_t w = ::write(fd, bytes.data() + off, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      const Status st = ioError("write failed", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return st;
    }
    off += static_cast<std::size_t>(w);
    if (progress) progress(off);
  }
  if (::fsync(fd) != 0) {
    const Status st = ioError("fsync failed", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return st;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const Status st = ioError("rename failed", path);
    ::unlink(tmp.c_str());
    return st;
  }
  return fsyncDir(dir.string());
}

Status saveMapFile(const std::string& path, StoredMap& map, const SaveProgress& progress) {
  if (map.obstacles.cells.size() != map.obstacles.geometry.cells())
    return makeError(ErrorCode::kInvalidArgument, "obstacle grid has " + std::to_string(map.obstacles.cells.size()) +
                                                      " cells for " + std::to_string(map.obstacles.geometry.width) + "x" +
                                                      std::to_string(map.obstacles.geometry.height));
  const std::vector<std::uint8_t> bytes = encodeMap(map);
  return writeFileAtomic(path, bytes, progress);
}

Result<StoredMap> loadMapFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return makeError(ErrorCode::kNotFound, "cannot open map file " + path + ": " + std::strerror(errno), path);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return makeError(ErrorCode::kIo, "read error on map file " + path, path);
  return decodeMap(bytes, path);
}

Status exportObstacleMapRos(const StoredMap& map, const std::string& yaml_path) {
  return writeRosMap(map.obstacles, yaml_path);
}

Result<OccupancyGrid> importObstacleMapRos(const std::string& yaml_path) { return readRosMap(yaml_path); }

// ---- MapStore ----

MapStore::MapStore(std::string directory) : dir_(std::move(directory)) {}

std::string MapStore::pathOf(const std::string& id) const { return (fs::path(dir_) / (id + ".bnmap")).string(); }

std::vector<MapMetadata> MapStore::list(std::vector<Error>* broken) const {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<MapMetadata> out;
  std::error_code ec;
  if (!fs::is_directory(dir_, ec)) return out;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string fn = e.path().filename().string();
    if (fn.empty() || fn[0] == '.' || e.path().extension() != ".bnmap") continue;  // temp files start with '.'
    auto m = loadMapFile(e.path().string());
    if (m.ok()) {
      out.push_back(m->meta);
    } else if (broken) {
      broken->push_back(m.error());
    }
  }
  std::sort(out.begin(), out.end(), [](const MapMetadata& a, const MapMetadata& b) { return a.id < b.id; });
  return out;
}

Result<StoredMap> MapStore::get(const std::string& id) const {
  if (!validMapId(id)) return makeError(ErrorCode::kInvalidArgument, "invalid map id '" + id + "'", "allowed: [A-Za-z0-9_-]{1,64}");
  std::lock_guard<std::mutex> lock(mu_);
  auto m = loadMapFile(pathOf(id));
  if (!m.ok() && m.error().code == ErrorCode::kNotFound) return makeError(ErrorCode::kNotFound, "no map '" + id + "'", dir_);
  return m;
}

Result<MapMetadata> MapStore::save(StoredMap map, const SaveProgress& progress) {
  if (!validMapId(map.meta.id))
    return makeError(ErrorCode::kInvalidArgument, "invalid map id '" + map.meta.id + "'", "allowed: [A-Za-z0-9_-]{1,64}");
  std::lock_guard<std::mutex> lock(mu_);
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) return makeError(ErrorCode::kIo, "cannot create map directory: " + ec.message(), dir_);
  const std::string path = pathOf(map.meta.id);
  int prev = 0;
  if (fs::exists(path)) {
    auto old = loadMapFile(path);
    if (old.ok()) prev = old->meta.version;
  }
  map.meta.version = std::max(map.meta.version, prev + 1);
  if (map.meta.created.empty()) map.meta.created = isoTimeNowUtc();
  const Status st = saveMapFile(path, map, progress);
  if (!st.ok()) return st.error();
  return map.meta;
}

Status MapStore::remove(const std::string& id) {
  if (!validMapId(id)) return makeError(ErrorCode::kInvalidArgument, "invalid map id '" + id + "'");
  if (active() == id) return makeError(ErrorCode::kConflict, "map '" + id + "' is active; activate another map first");
  std::lock_guard<std::mutex> lock(mu_);
  const std::string path = pathOf(id);
  if (::unlink(path.c_str()) != 0) {
    if (errno == ENOENT) return makeError(ErrorCode::kNotFound, "no map '" + id + "'", dir_);
    return ioError("cannot delete map", path);
  }
  return fsyncDir(dir_);
}

Status MapStore::activate(const std::string& id) {
  auto m = get(id);
  if (!m.ok()) return m.error();
  std::lock_guard<std::mutex> lock(mu_);
  const std::string text = id + "\n";
  return writeFileAtomic((fs::path(dir_) / "active").string(), std::vector<std::uint8_t>(text.begin(), text.end()));
}

std::optional<std::string> MapStore::active() const {
  std::ifstream f(fs::path(dir_) / "active");
  std::string id;
  if (!(f >> id) || !validMapId(id)) return std::nullopt;
  return id;
}

}  // namespace bisnav
