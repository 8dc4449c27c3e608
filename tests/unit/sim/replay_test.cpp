// Replay loaders on the shared ETH/UCY and CITR/DUT files (counts, plausible speeds), bad input
// (column, duplicate rows with line numbers, out-of-order rows), and the placement transform.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "drivers/sim/trajectory_replay.hpp"
#include "drivers/sim/world.hpp"

namespace bisnav::sim {
namespace {

const std::string kData = "../shared/data/";

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

#define NEED_DATA()                                                                         \
  if (!std::filesystem::exists("../shared")) GTEST_SKIP() << "../shared is absent (public test data)"

TEST(SimReplay, EthUcyFilesLoadWithPlausibleSpeeds) {
  NEED_DATA();
  struct Case {
    const char* file;
    double spf;
    std::size_t rows, peds;
  };
  // Rows and pedestrian counts from ../shared/data/SOURCES.md §1a. biwi_eth is resampled: one
  // 10-frame step is ~0.667 s, so 0.0667 s per frame id.
  for (const Case& c : {Case{"crowds_zara01.txt", 0.04, 5153, 148}, Case{"students001.txt", 0.04, 21813, 415},
                        Case{"biwi_hotel.txt", 0.04, 6543, 389}, Case{"biwi_eth.txt", 0.4 / 6.0, 5492, 360},
                        Case{"uni_examples.txt", 0.04, 2747, 118}}) {
    auto s = loadEthUcy(kData + "eth_ucy_trajectron/" + c.file, c.spf);
    ASSERT_TRUE(s.ok()) << s.error().toString();
    EXPECT_EQ(s->rows, c.rows) << c.file;
    EXPECT_EQ(s->tracks.size(), c.peds) << c.file;
    const double m = median(sampleSpeeds(*s));
    EXPECT_GT(m, 0.5) << c.file;
    EXPECT_LT(m, 2.0) << c.file;
  }
}

TEST(SimReplay, VciCsvFilesLoadWithPlausibleSpeeds) {
  NEED_DATA();
  for (const auto& [file, fps] : {std::pair{"citr_vehicle_crowd/vci_front/front_interaction_01_traj_ped_filtered.csv", 29.97},
                                  std::pair{"citr_vehicle_crowd/vci_back/back_interaction_01_traj_ped_filtered.csv", 29.97},
                                  std::pair{"dut_vehicle_crowd/intersection_01_traj_ped_filtered.csv", 23.98}}) {
    auto s = loadVciCsv(kData + file, fps);
    ASSERT_TRUE(s.ok()) << s.error().toString();
    EXPECT_GT(s->tracks.size(), 5u) << file;
    // Speeds over 10-frame windows (the per-frame Kalman-smoothed steps are tiny and noisy).
    std::vector<double> v;
    for (const auto& [id, tr] : s->tracks)
      for (std::size_t i = 10; i < tr.size(); i += 10) v.push_back((tr[i].p - tr[i - 10].p).norm() / (tr[i].t - tr[i - 10].t));
    ASSERT_FALSE(v.empty());
    const double m = median(v);
    EXPECT_GT(m, 0.5) << file;
    EXPECT_LT(m, 2.0) << file;
  }
}

TEST(SimReplay, BadInputNamesLineAndColumn) {
  auto r = parseEthUcy("0.0\t1.0\t1.0\t2.0\n10.0\t1.0\tabc\t2.0\n", "peds.txt", 0.04);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("peds.txt:2"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("column 3 (x)"), std::string::npos) << r.error().message;

  r = parseEthUcy("0 1 1 2\n10 1 1.1 2\n10 1 1.2 2\n", "dup.txt", 0.04);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("dup.txt:3"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("line 2"), std::string::npos) << r.error().message;

  r = parseVciCsv("id,frame,label,x_est,y_est,vx_est,vy_est\n1,2,ped,1.0,2.0,0,0\n1,3,ped,1.0\n", "c.csv", 30.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("c.csv:3"), std::string::npos) << r.error().message;

  r = parseVciCsv("id,frame,x,y\n", "h.csv", 30.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("h.csv:1"), std::string::npos);
}

TEST(SimReplay, OutOfOrderRowsAreSorted) {
  auto r = parseEthUcy("20 1 2.0 0\n0 1 0.0 0\n10 1 1.0 0\n", "o.txt", 0.04);
  ASSERT_TRUE(r.ok());
  const auto& tr = r->tracks.at(1);
  ASSERT_EQ(tr.size(), 3u);
  EXPECT_DOUBLE_EQ(tr[0].p.x(), 0.0);
  EXPECT_DOUBLE_EQ(tr[2].p.x(), 2.0);
  EXPECT_DOUBLE_EQ(tr[2].t, 0.8);
}

TEST(SimReplay, PlacementInterpolationAppearAndLeave) {
  auto r = parseEthUcy("0 1 0 0\n10 1 1 0\n20 1 2 0\n", "p.txt", 0.1);  // 1 m/s along x, t 0..2 s
  ASSERT_TRUE(r.ok());
  ReplayPlacement pl;
  pl.offset = Vec2(10.0, 5.0);
  pl.rotation = kPi / 2;
  pl.time_offset = 3.0;
  pl.time_scale = 2.0;  // twice as slow
  ReplayCrowd crowd(std::make_shared<const TrajectorySet>(std::move(*r)), pl, 100);
  WorldSpec ws;
  auto w = World::create(ws);
  ASSERT_TRUE(w.ok());
  std::vector<Pedestrian> out;
  crowd.step(2.9, 0.1, **w, {}, {});
  crowd.appendActive(&out);
  EXPECT_TRUE(out.empty());  // not yet appeared
  crowd.step(4.0, 0.1, **w, {}, {});
  crowd.appendActive(&out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 100);
  // t_file = 0.5 s -> x_file = 0.5, rotated +90 deg -> (0, 0.5) + offset.
  EXPECT_NEAR(out[0].position.x(), 10.0, 1e-9);
  EXPECT_NEAR(out[0].position.y(), 5.5, 1e-9);
  EXPECT_NEAR(out[0].velocity.y(), 0.5, 1e-9);
  out.clear();
  crowd.step(7.1, 0.1, **w, {}, {});
  crowd.appendActive(&out);
  EXPECT_TRUE(out.empty());  // left after its last sample (t = 3 + 2 * 2 = 7 s)
}


// A crowd of the ETH/UCY text (0.1 s per frame id), id_base 100, in an empty world (emptyWorld()).
std::unique_ptr<ReplayCrowd> crowdOf(const std::string& text, const ReplayPlacement& pl) {
  auto r = parseEthUcy(text, "t.txt", 0.1);
  EXPECT_TRUE(r.ok()) << r.error().toString();
  if (!r.ok()) return nullptr;
  return std::make_unique<ReplayCrowd>(std::make_shared<const TrajectorySet>(std::move(*r)), pl, 100);
}

const World& emptyWorld() {
  static const auto w = World::create(WorldSpec{});
  return **w;
}

std::vector<Pedestrian> at(ReplayCrowd& crowd, double t, const CarView& car = {}) {
  std::vector<Pedestrian> out;
  crowd.step(t, 0.05, emptyWorld(), car, {});
  crowd.appendActive(&out);
  return out;
}

TEST(SimReplay, WalkInAndWalkOutContinueTheEndVelocities) {
  // Track 1 walks 1 m/s along x for t 0..2 s; track 2 stands at (20, 0) for 2 s.
  ReplayPlacement pl;
  pl.time_offset = 10.0;
  pl.walk_in_s = 1.0;
  pl.walk_out_s = 1.5;
  auto crowd = crowdOf("0 1 0 0\n10 1 1 0\n20 1 2 0\n0 2 20 0\n20 2 20 0\n", pl);
  ASSERT_TRUE(crowd);
  EXPECT_TRUE(at(*crowd, 8.9).empty());  // before the walk-in
  auto p = at(*crowd, 9.5);              // walking in: 0.5 s before the first sample
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0].position.x(), -0.5, 1e-9);
  EXPECT_NEAR(p[0].velocity.x(), 1.0, 1e-9);
  // The standing track walks in at the walk pace from outside the recording (the centre is x = 10).
  EXPECT_NEAR(p[1].position.x(), 20.0 + 0.5 * kReplayWalkPace, 1e-9);
  EXPECT_NEAR(p[1].velocity.x(), -kReplayWalkPace, 1e-9);
  p = at(*crowd, 13.0);  // 1 s after the last sample (t = 12)
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NEAR(p[0].position.x(), 3.0, 1e-9);
  EXPECT_NEAR(p[1].position.x(), 21.0, 1e-9);  // walks out away from the centre
  EXPECT_TRUE(at(*crowd, 13.6).empty());      // the walk-out is over
}

// Largest step of one id between consecutive ticks over `seconds` of sim time, and the most
// pedestrians present at once.
std::pair<double, std::size_t> largestStep(ReplayCrowd& crowd, double seconds) {
  std::map<int, Vec2> last;
  double worst = 0.0;
  std::size_t most = 0;
  for (double t = 0.0; t < seconds; t += 0.05) {
    std::map<int, Vec2> now;
    for (const auto& q : at(crowd, t)) {
      EXPECT_TRUE(now.emplace(q.id, q.position).second) << "two pedestrians share id " << q.id;
      if (auto it = last.find(q.id); it != last.end()) worst = std::max(worst, (q.position - it->second).norm());
    }
    most = std::max(most, now.size());
    last = std::move(now);
  }
  return {worst, most};
}

TEST(SimReplay, ALoopedClipWithWalksHasNoTeleportAndDistinctRepetitions) {
  // 1.2 m/s along x for 2 s, looped: without walks the pedestrian jumps 2.4 m back at every restart.
  const std::string text = "0 7 0 0\n10 7 1.2 0\n20 7 2.4 0\n";
  ReplayPlacement pl;
  pl.loop = true;
  auto raw = crowdOf(text, pl);
  ASSERT_TRUE(raw);
  const auto [raw_step, raw_most] = largestStep(*raw, 10.0);
  EXPECT_GT(raw_step, 2.0);  // the restart teleport
  EXPECT_EQ(raw_most, 1u);
  pl.walk_in_s = 1.5;
  pl.walk_out_s = 1.5;  // a repetition lasts 5 s, one starts every 2 s: up to 3 at once
  auto walked = crowdOf(text, pl);
  ASSERT_TRUE(walked);
  const auto [step, most] = largestStep(*walked, 10.0);
  EXPECT_LE(step, 1.2 * 0.05 + 1e-9);  // every id moves at its walking speed, never jumps
  EXPECT_EQ(most, 3u);
}

TEST(SimReplay, NobodyAppearsWithinTheSpawnClearanceOfTheCar) {
  // Two tracks 0..2 s: one starts 1.0 m from the car's footprint (x = 3), one 6 m away (x = 8).
  const std::string text = "0 1 3 0\n20 1 3 2\n0 2 8 0\n20 2 8 2\n";
  CarView car;
  car.footprint = {Vec2(-2, -1), Vec2(2, -1), Vec2(2, 1), Vec2(-2, 1)};
  auto ids = [&](ReplayCrowd& crowd, double t) {
    std::vector<int> v;
    for (const auto& q : at(crowd, t, car)) v.push_back(q.id);
    return v;
  };
  ReplayPlacement pl;
  pl.loop = true;
  pl.spawn_clearance_m = 2.0;
  auto crowd = crowdOf(text, pl);
  ASSERT_TRUE(crowd);
  EXPECT_EQ(ids(*crowd, 0.0), std::vector<int>{101});  // 1.0 - 0.25 m < 2 m: left out
  EXPECT_EQ(ids(*crowd, 1.0), std::vector<int>{101});  // ... for the whole repetition, though now farther
  EXPECT_EQ(crowd->spawnsLeftOut(), 1u);
  car.footprint = {Vec2(-12, -1), Vec2(-8, -1), Vec2(-8, 1), Vec2(-12, 1)};  // the car has gone
  EXPECT_EQ(ids(*crowd, 2.5), (std::vector<int>{100, 101}));  // the next repetition appears
  EXPECT_EQ(crowd->spawnsLeftOut(), 1u);

  car.footprint = {Vec2(-2, -1), Vec2(2, -1), Vec2(2, 1), Vec2(-2, 1)};
  pl.spawn_clearance_m = 0.5;
  auto near = crowdOf(text, pl);
  ASSERT_TRUE(near);
  EXPECT_EQ(ids(*near, 0.0), (std::vector<int>{100, 101}));
  EXPECT_EQ(near->spawnsLeftOut(), 0u);
}

}  // namespace
}  // namespace bisnav::sim
