#pragma once
// Map files (issue 4 §4): one map = landmark map + obstacle grid + metadata
// (id, name, version, created, resolution, origin, checksum).
//
// File format `bisnav map v1` (extension .bnmap):
//   line 1   "bisnav map v1"
//   line 2   one JSON object: {"format":1,"id","name","version","created","resolution","origin":[x,y],
//            "width","height","landmarks":[[id,x,y,cxx,cxy,cyy,observations],...],"payload_bytes",
//            "checksum":"sha256:<hex>"}
//   payload  the obstacle grid, run-length encoded: repeated (uint8 value, uint32 little-endian run).
// The checksum is SHA-256 over line 2 serialised WITHOUT the "checksum" key (nlohmann dump, sorted
// keys) followed by the payload bytes.
//
// Saving is atomic: write a temp file in the same directory, fsync it, rename over the target,
// fsync the directory. A crash or kill at any point leaves either the old or the new file, never a
// damaged one; a failed save or load never touches the previous map. Loading verifies the magic
// line, the format version, the header keys, the payload length and the checksum, and the error
// names what is wrong (kCorrupt) and the file.
//
// MapStore: a directory of maps with list/get/save/remove/activate (the REST `maps` resource).
// The active map id is kept in the file "active" (written atomically). Thread-safety: MapStore
// serialises its own operations with a mutex; several processes on one directory are not supported.
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "navigation/core/grid.hpp"
#include "navigation/core/result.hpp"
#include "navigation/slam/landmark_types.hpp"

namespace bisnav {

inline constexpr int kMapFormatVersion = 1;

struct MapMetadata {
  std::string id;        // [A-Za-z0-9_-]{1,64}
  std::string name;      // free text
  int version = 0;       // revision, incremented by each save of the same id
  std::string created;   // ISO-8601 UTC, set on save when empty
  double resolution = 0.05;
  Vec2 origin = Vec2::Zero();
  int width = 0, height = 0;
  std::size_t landmarks = 0;
  std::string checksum;  // "sha256:<hex>", filled on save/load
};

struct StoredMap {
  MapMetadata meta;
  LandmarkMap landmarks;
  OccupancyGrid obstacles;
};

// Test hook: called after each chunk written to the temp file (bytes written so far).
using SaveProgress = std::function<void(std::size_t)>;

std::vector<std::uint8_t> encodeMap(StoredMap& map);  // fills meta.checksum/width/height/...
Result<StoredMap> decodeMap(const std::vector<std::uint8_t>& bytes, const std::string& source);
Status saveMapFile(const std::string& path, StoredMap& map, const SaveProgress& progress = {});
Result<StoredMap> loadMapFile(const std::string& path);
// Atomic file replacement (temp + fsync + rename + fsync dir). Exposed for the "active" file.
Status writeFileAtomic(const std::string& path, const std::vector<std::uint8_t>& bytes,
                       const SaveProgress& progress = {}, std::size_t chunk = 1 << 16);

// ROS map_server export/import of the obstacle grid (PGM + YAML, via grid_io).
Status exportObstacleMapRos(const StoredMap& map, const std::string& yaml_path);
Result<OccupancyGrid> importObstacleMapRos(const std::string& yaml_path);

bool validMapId(const std::string& id);
std::string isoTimeNowUtc();

class MapStore {
 public:
  explicit MapStore(std::string directory);  // created on first save when missing
  const std::string& directory() const { return dir_; }

  // Every readable map's metadata, sorted by id. Unreadable files are reported in `broken`.
  std::vector<MapMetadata> list(std::vector<Error>* broken = nullptr) const;
  Result<StoredMap> get(const std::string& id) const;
  // Saves (creates or replaces) map.meta.id; version = previous version + 1; created set when empty.
  Result<MapMetadata> save(StoredMap map, const SaveProgress& progress = {});
  Status remove(const std::string& id);  // kConflict when it is the active map
  Status activate(const std::string& id);  // verifies that the map loads first
  std::optional<std::string> active() const;
  std::string pathOf(const std::string& id) const;

 private:
  std::string dir_;
  mutable std::mutex mu_;
};

}  // namespace bisnav
