// Replay loaders on the shared ETH/UCY and CITR/DUT files (counts, plausible speeds), bad input
// (column, duplicate rows with line numbers, out-of-order rows), and the placement transform.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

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

}  // namespace
}  // namespace bisnav::sim
