// Map files (issue 4 §4 tests): round trip, corrupt/truncated files named precisely, a writer
// killed during save (fork + SIGKILL) leaves the previous map loadable, map directory API.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "server/runtime/map_store.hpp"

namespace bisnav {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  fs::path p;
  TempDir() {
    p = fs::temp_directory_path() / ("bisnav_maps_" + std::to_string(::getpid()) + "_" +
                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~TempDir() { fs::remove_all(p); }
};

StoredMap sampleMap(const std::string& id, int w = 200, int h = 150, int seed = 1) {
  StoredMap m;
  m.meta.id = id;
  m.meta.name = "car park " + id;
  m.obstacles.geometry.width = w;
  m.obstacles.geometry.height = h;
  m.obstacles.geometry.resolution = 0.05;
  m.obstacles.geometry.origin = Vec2(-3.5, 2.25);
  m.obstacles.cells.resize(m.obstacles.geometry.cells());
  for (std::size_t k = 0; k < m.obstacles.cells.size(); ++k)
    m.obstacles.cells[k] = (k * 7 + static_cast<std::size_t>(seed)) % 13 == 0 ? OccupancyGrid::kOccupied
                           : (k / 97) % 5 == 0                               ? OccupancyGrid::kUnknown
                                                                             : OccupancyGrid::kFree;
  for (int i = 0; i < 12; ++i) {
    Eigen::Matrix2d c;
    c << 1e-4 * (i + 1), 2e-6, 2e-6, 2e-4;
    m.landmarks.landmarks.push_back({i * 3 + seed, Vec2(i * 1.25, -i * 0.5 + seed), c, 10 + i});
  }
  return m;
}

std::vector<std::uint8_t> readAll(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}
void writeAll(const fs::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST(MapStore, SaveLoadRoundTrip) {
  TempDir d;
  StoredMap m = sampleMap("lot1");
  m.meta.created = "2024-05-01T10:00:00Z";
  const std::string path = (d.p / "lot1.bnmap").string();
  ASSERT_TRUE(saveMapFile(path, m).ok());
  const auto r = loadMapFile(path);
  ASSERT_TRUE(r.ok()) << r.error().toString();
  EXPECT_EQ(r->meta.id, "lot1");
  EXPECT_EQ(r->meta.name, "car park lot1");
  EXPECT_EQ(r->meta.created, "2024-05-01T10:00:00Z");
  EXPECT_EQ(r->meta.checksum, m.meta.checksum);
  EXPECT_EQ(r->meta.checksum.rfind("sha256:", 0), 0u);
  EXPECT_EQ(r->obstacles.cells, m.obstacles.cells);
  EXPECT_EQ(r->obstacles.geometry.width, 200);
  EXPECT_DOUBLE_EQ(r->obstacles.geometry.origin.x(), -3.5);
  ASSERT_EQ(r->landmarks.landmarks.size(), m.landmarks.landmarks.size());
  for (std::size_t i = 0; i < m.landmarks.landmarks.size(); ++i) {
    EXPECT_EQ(r->landmarks.landmarks[i].id, m.landmarks.landmarks[i].id);
    EXPECT_EQ(r->landmarks.landmarks[i].p, m.landmarks.landmarks[i].p);
    EXPECT_EQ(r->landmarks.landmarks[i].cov, m.landmarks.landmarks[i].cov);
  }
}

TEST(MapStore, CorruptAndTruncatedFilesNameWhatIsWrong) {
  TempDir d;
  StoredMap m = sampleMap("x");
  const fs::path path = d.p / "x.bnmap";
  ASSERT_TRUE(saveMapFile(path.string(), m).ok());
  const auto good = readAll(path);
  auto expectError = [&](const std::vector<std::uint8_t>& bytes, const std::string& needle) {
    writeAll(path, bytes);
    const auto r = loadMapFile(path.string());
    ASSERT_FALSE(r.ok()) << needle;
    EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(path.string()), std::string::npos);
  };
  auto trunc = good;
  trunc.resize(good.size() - 100);
  expectError(trunc, "truncated");
  auto flipped = good;
  flipped[good.size() - 3] ^= 0x5a;
  expectError(flipped, "checksum mismatch");
  std::vector<std::uint8_t> v2 = good;
  v2[std::string("bisnav map v").size()] = '2';
  expectError(v2, "unsupported format version");
  expectError(std::vector<std::uint8_t>{'h', 'e', 'l', 'l', 'o', '\n'}, "not a bisnav map file");
  expectError({}, "empty file");
  auto header_cut = good;
  header_cut.resize(40);
  expectError(header_cut, "truncated in the header");
  // A header edit (name changed) without recomputing the checksum.
  std::string text(good.begin(), good.end());
  const auto pos = text.find("car park x");
  text[pos] = 'C';
  expectError(std::vector<std::uint8_t>(text.begin(), text.end()), "checksum mismatch");
  const auto missing = loadMapFile((d.p / "nope.bnmap").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
}

// The writer is really killed (SIGKILL from inside the write loop, after the first chunk of the
// temp file): the previous map must load unchanged and no partial file replaces it.
TEST(MapStore, KillDuringSaveLeavesPreviousMapLoadable) {
  TempDir d;
  MapStore store(d.p.string());
  ASSERT_TRUE(store.save(sampleMap("lot", 200, 150, 1)).ok());
  const auto before = store.get("lot");
  ASSERT_TRUE(before.ok());
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    MapStore child(d.p.string());
    StoredMap big = sampleMap("lot", 3000, 3000, 2);  // several MB of payload
    (void)child.save(big, [](std::size_t written) {
      if (written >= (1u << 16)) ::kill(::getpid(), SIGKILL);
    });
    ::_exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
  const auto after = store.get("lot");
  ASSERT_TRUE(after.ok()) << after.error().toString();
  EXPECT_EQ(after->meta.checksum, before->meta.checksum);
  EXPECT_EQ(after->obstacles.cells, before->obstacles.cells);
  // The half-written temp file is not listed as a map.
  std::vector<Error> broken;
  const auto list = store.list(&broken);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_TRUE(broken.empty());
}

// The parent kills a child that saves new versions in a loop at an arbitrary moment; whatever the
// moment, the file on disk is one complete version.
TEST(MapStore, KillAtArbitraryTimeNeverDamagesTheMap) {
  TempDir d;
  MapStore store(d.p.string());
  ASSERT_TRUE(store.save(sampleMap("lot", 200, 150, 1)).ok());
  for (int trial = 0; trial < 3; ++trial) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      MapStore child(d.p.string());
      for (int k = 0;; ++k) (void)child.save(sampleMap("lot", 1500, 1500, k % 5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(40 + 35 * trial));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    const auto m = store.get("lot");
    ASSERT_TRUE(m.ok()) << "trial " << trial << ": " << m.error().toString();
  }
}

TEST(MapStore, DirectoryApi) {
  TempDir d;
  MapStore store((d.p / "maps").string());
  EXPECT_TRUE(store.list().empty());
  auto a = store.save(sampleMap("a"));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->version, 1);
  EXPECT_FALSE(a->created.empty());
  a = store.save(sampleMap("a"));
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->version, 2);
  ASSERT_TRUE(store.save(sampleMap("b")).ok());
  EXPECT_EQ(store.list().size(), 2u);
  EXPECT_FALSE(store.active().has_value());
  ASSERT_TRUE(store.activate("a").ok());
  EXPECT_EQ(store.active(), std::optional<std::string>("a"));
  EXPECT_EQ(store.remove("a").error().code, ErrorCode::kConflict);
  EXPECT_TRUE(store.remove("b").ok());
  EXPECT_EQ(store.remove("b").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(store.get("b").error().code, ErrorCode::kNotFound);
  EXPECT_EQ(store.activate("zzz").error().code, ErrorCode::kNotFound);
  StoredMap bad = sampleMap("../etc");
  EXPECT_EQ(store.save(bad).error().code, ErrorCode::kInvalidArgument);
  // A corrupt file in the directory is reported, not listed, and cannot be activated.
  writeAll(d.p / "maps" / "c.bnmap", {'b', 'a', 'd', '\n'});
  std::vector<Error> broken;
  EXPECT_EQ(store.list(&broken).size(), 1u);
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_EQ(store.activate("c").error().code, ErrorCode::kCorrupt);
  EXPECT_EQ(store.active(), std::optional<std::string>("a"));
}

TEST(MapStore, RosExportImport) {
  TempDir d;
  StoredMap m = sampleMap("r", 60, 40);
  const std::string yaml = (d.p / "r.yaml").string();
  ASSERT_TRUE(exportObstacleMapRos(m, yaml).ok());
  const auto g = importObstacleMapRos(yaml);
  ASSERT_TRUE(g.ok()) << g.error().toString();
  EXPECT_EQ(g->geometry.width, 60);
  EXPECT_EQ(g->geometry.height, 40);
  EXPECT_EQ(g->cells, m.obstacles.cells);
}

}  // namespace
}  // namespace bisnav
