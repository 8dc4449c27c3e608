// `bisnav landmark log v1` (issue 4 §5): parse errors with line numbers, replay metrics on a
// synthetic log with truth, Victoria Park (real data) runs to the end without ids.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/runtime/landmark_log.hpp"
#include "tests/unit/slam/synthetic_drive.hpp"

namespace bisnav {
namespace {

Result<LandmarkLog> parse(const std::string& text) {
  std::istringstream in(text);
  return parseLandmarkLog(in, "test.log");
}

TEST(LandmarkLog, ParsesRecordsAndComments) {
  const auto r = parse("bisnav landmark log v1\n# comment\n\nodom 0.1 0.5 0 0.01  # trailing\nobs 0.1 3 4\nobs 0.1 3 -4 7\n"
                       "truth 0.1 0.5 0 0.01\ntruth_landmark 7 1 2\n");
  ASSERT_TRUE(r.ok()) << r.error().toString();
  ASSERT_EQ(r->records.size(), 5u);
  EXPECT_EQ(r->records[1].id, -1);
  EXPECT_EQ(r->records[2].id, 7);
  EXPECT_EQ(r->records[2].line, 6);
  EXPECT_EQ(r->records[4].kind, LogRecordKind::kTruthLandmark);
}

TEST(LandmarkLog, BadLinesNameTheLine) {
  struct Case {
    std::string text, needle;
  };
  for (const auto& c : {Case{"odom 0 1 2\n", "test.log:1: 'odom' takes 4 values"},
                        Case{"# x\nodom 0 1 2 3\nobs 1 2 x\n", "test.log:3: column 4 ('x')"},
                        Case{"obs 1 nan 2\n", "test.log:1: column 3 ('nan') is not a finite number"},
                        Case{"\n\nfoo 1 2\n", "test.log:3: unknown record 'foo'"},
                        Case{"bisnav landmark log v2\n", "test.log:1: unsupported header"},
                        Case{"obs 1 2 3 4.5\n", "test.log:1: obs id '4.5'"}}) {
    const auto r = parse(c.text);
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_EQ(r.error().code, ErrorCode::kParse);
    EXPECT_NE(r.error().message.find(c.needle), std::string::npos) << r.error().message;
  }
}

TEST(LandmarkLog, ReplaySyntheticWithTruth) {
  const auto lms = test::randomLandmarks(35, 40, 30, 21);
  const auto steps = test::ellipseDrive(lms, 14, 9, 250, 15.0, 0.03, 0.03, 22);
  LandmarkLog log;
  for (std::size_t q = 0; q < lms.size(); ++q)
    log.records.push_back({LogRecordKind::kTruthLandmark, 0, lms[q].x(), lms[q].y(), 0, static_cast<int>(q), 0});
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const double t = 0.1 * static_cast<double>(k);
    const auto& s = steps[k];
    if (k > 0) log.records.push_back({LogRecordKind::kOdom, t, s.odom_delta.x, s.odom_delta.y, s.odom_delta.theta, -1, 0});
    log.records.push_back({LogRecordKind::kTruth, t, s.truth.x, s.truth.y, s.truth.theta, -1, 0});
    for (const auto& o : s.obs) log.records.push_back({LogRecordKind::kObs, t, o.p.x(), o.p.y(), 0, o.id, 0});
  }
  // Round trip through the text format.
  std::stringstream ss;
  writeLandmarkLog(ss, log);
  const auto back = parseLandmarkLog(ss, "mem");
  ASSERT_TRUE(back.ok()) << back.error().toString();
  ASSERT_EQ(back->records.size(), log.records.size());
  for (auto f : {SlamFilterType::kGpf, SlamFilterType::kEkf}) {
    for (bool ignore : {false, true}) {
      ReplayOptions o;
      o.filter = f;
      o.ignore_ids = ignore;
      o.odom_sigma = 0.04;
      o.obs_sigma = 0.03;
      const auto r = replayLandmarkLog(*back, o);
      ASSERT_TRUE(r.ok());
      EXPECT_EQ(r->poses, steps.size());
      EXPECT_TRUE(r->has_truth);
      EXPECT_LT(r->ate_rms_m, 0.08) << r->filter << " ignore=" << ignore;
      EXPECT_LT(r->landmark_rms_m, 0.08) << r->filter << " ignore=" << ignore;
      EXPECT_GT(r->association_precision, 0.99);
      EXPECT_GT(r->association_recall, 0.95);
      EXPECT_GE(r->landmarks, 25u);
    }
  }
}

TEST(LandmarkLog, VictoriaParkRunsToTheEndWithoutIds) {
  const std::string path = "../shared/data/victoria_park_gtsam/victoria_park.txt";
  if (!std::filesystem::exists("../shared")) GTEST_SKIP() << "../shared is absent (public data not mounted)";
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  const auto log = convertVictoriaGtsam(in, path);
  ASSERT_TRUE(log.ok()) << log.error().toString();
  EXPECT_EQ(log->records.size(), 6968u + 3640u);  // SOURCES.md §2b counts
  ReplayOptions o;
  o.ignore_ids = true;
  o.obs_sigma = 0.5;
  const auto r = replayLandmarkLog(*log, o);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->observations, 3640u);
  EXPECT_EQ(r->poses, 6968u);
  EXPECT_GT(r->landmarks, 60u);
  EXPECT_LT(r->landmarks, 200u);
  EXPECT_GT(r->association_precision, 0.9);
}

TEST(LandmarkLog, VictoriaConverterNamesBadLine) {
  std::istringstream in("ODOMETRY 0 1 0.1 0 0 1e-4 0 0 4e-6 0 4e-6\nLANDMARK 1 x 3 4 0.4 0 0.4\n");
  const auto r = convertVictoriaGtsam(in, "vp.txt");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("vp.txt:2"), std::string::npos);
}

}  // namespace
}  // namespace bisnav
