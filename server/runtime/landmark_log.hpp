#pragma once
// Landmark log replay (issue 4 §5): the plain-text format `bisnav landmark log v1`.
//   # comment (also trailing), blank lines ignored; the first non-comment line may be the header
//   "bisnav landmark log v1" (optional, but another version is an error);
//   odom <t> <dx> <dy> <dtheta>       motion since the previous odom line, vehicle frame at the previous pose
//   obs <t> <x> <y> [<id>]            one landmark at time t, vehicle frame (m); id -1 = unknown
//   truth <t> <x> <y> <theta>         optional ground-truth pose
//   truth_landmark <id> <x> <y>       optional ground-truth landmark
// Observations at time t refer to the pose after all odom lines with time <= t.
// Parse errors name the source and the line number (kParse); non-finite numbers are errors too.
// Replay runs a LandmarkSlam over the log and scores it against the truth when present.
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "navigation/core/pose2.hpp"
#include "navigation/core/result.hpp"
#include "navigation/slam/landmark_slam.hpp"

namespace bisnav {

enum class LogRecordKind { kOdom, kObs, kTruth, kTruthLandmark };

struct LogRecord {
  LogRecordKind kind = LogRecordKind::kOdom;
  double t = 0.0;
  double a = 0.0, b = 0.0, c = 0.0;  // odom dx dy dtheta | obs x y | truth x y theta | truth_landmark x y
  int id = -1;                       // obs / truth_landmark
  int line = 0;                      // 1-based line in the source
};

struct LandmarkLog {
  std::vector<LogRecord> records;
};

Result<LandmarkLog> parseLandmarkLog(std::istream& in, const std::string& source);
Result<LandmarkLog> readLandmarkLog(const std::string& path);
void writeLandmarkLog(std::ostream& out, const LandmarkLog& log, const std::string& comment = {});

// GTSAM/iSAM Victoria Park text (SOURCES.md §2b): `ODOMETRY i j dx dy dth cov...` and
// `LANDMARK i l x y v...` -> v1 records. Time = pose index (the file has no stamps); landmark ids
// are kept. Errors name the line.
Result<LandmarkLog> convertVictoriaGtsam(std::istream& in, const std::string& source);

struct ReplayOptions {
  SlamFilterType filter = SlamFilterType::kGpf;
  bool ignore_ids = false;
  double odom_sigma = 0.05;  // m per m travelled (and rad per m); rot per rad = 0.05
  double obs_sigma = 0.1;    // m, per axis
};

struct ReplayReport {
  std::string filter;
  std::size_t poses = 0, landmarks = 0, observations = 0, updates = 0;
  bool has_truth = false, has_truth_landmarks = false;
  double ate_rms_m = 0, ate_max_m = 0, heading_rms_deg = 0, landmark_rms_m = 0;
  double association_precision = 0, association_recall = 0;
  double update_ms_p50 = 0, update_ms_p99 = 0;
  std::vector<std::pair<double, Pose2>> trajectory;  // one pose per distinct time, after its events
  LandmarkMap map;
};

Result<ReplayReport> replayLandmarkLog(const LandmarkLog& log, const ReplayOptions& opt);

}  // namespace bisnav
