// `bisnav landmark log v1` parser/writer, Victoria Park conversion and replay (see landmark_log.hpp).
#include "server/runtime/landmark_log.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include "navigation/slam/odometry_prediction.hpp"
#include "navigation/slam/slam_metrics.hpp"

namespace bisnav {
namespace {

Error lineError(const std::string& src, int line, const std::string& msg, const std::string& text) {
  return makeError(ErrorCode::kParse, src + ":" + std::to_string(line) + ": " + msg, "line: " + text);
}

bool parseDouble(const std::string& s, double& v) {
  try {
    std::size_t pos = 0;
    v = std::stod(s, &pos);
    return pos == s.size() && std::isfinite(v);
  } catch (...) {
    return false;
  }
}
bool parseInt(const std::string& s, int& v) {
  try {
    std::size_t pos = 0;
    const long x = std::stol(s, &pos);
    if (pos != s.size() || x < -1 || x > 1000000000) return false;
    v = static_cast<int>(x);
    return true;
  } catch (...) {
    return false;
  }
}

}  // namespace

Result<LandmarkLog> parseLandmarkLog(std::istream& in, const std::string& src) {
  LandmarkLog log;
  std::string raw;
  int line = 0;
  bool first = true;
  while (std::getline(in, raw)) {
    ++line;
    std::string text = raw.substr(0, raw.find('#'));
    std::istringstream ss(text);
    std::vector<std::string> tok;
    for (std::string w; ss >> w;) tok.push_back(w);
    if (tok.empty()) continue;
    if (first && tok[0] == "bisnav") {
      first = false;
      if (tok.size() != 4 || tok[1] != "landmark" || tok[2] != "log" || tok[3] != "v1")
        return lineError(src, line, "unsupported header (expected 'bisnav landmark log v1')", raw);
      continue;
    }
    first = false;
    LogRecord r;
    r.line = line;
    const std::string& k = tok[0];
    std::size_t nums = 0;
    if (k == "odom") {
      r.kind = LogRecordKind::kOdom;
      nums = 4;
    } else if (k == "obs") {
      r.kind = LogRecordKind::kObs;
      nums = 3;
    } else if (k == "truth") {
      r.kind = LogRecordKind::kTruth;
      nums = 4;
    } else if (k == "truth_landmark") {
      r.kind = LogRecordKind::kTruthLandmark;
      nums = 3;
    } else {
      return lineError(src, line, "unknown record '" + k + "' (expected odom, obs, truth, truth_landmark)", raw);
    }
    const bool obs_id = r.kind == LogRecordKind::kObs && tok.size() == 5;
    if (tok.size() != nums + 1 && !obs_id)
      return lineError(src, line, "'" + k + "' takes " + std::to_string(nums) + (r.kind == LogRecordKind::kObs ? " or 4" : "") +
                                      " values, got " + std::to_string(tok.size() - 1), raw);
    double v[4] = {0, 0, 0, 0};
    std::size_t first_num = 1;
    if (r.kind == LogRecordKind::kTruthLandmark) {
      if (!parseInt(tok[1], r.id) || r.id < 0) return lineError(src, line, "truth_landmark id '" + tok[1] + "' is not an integer >= 0", raw);
      first_num = 2;
    }
    for (std::size_t q = first_num; q <= nums; ++q)
      if (!parseDouble(tok[q], v[q - first_num]))
        return lineError(src, line, "column " + std::to_string(q + 1) + " ('" + tok[q] + "') is not a finite number", raw);
    if (r.kind == LogRecordKind::kTruthLandmark) {
      r.a = v[0];
      r.b = v[1];
    } else {
      r.t = v[0];
      r.a = v[1];
      r.b = v[2];
      r.c = v[3];
    }
    if (obs_id && !parseInt(tok[4], r.id)) return lineError(src, line, "obs id '" + tok[4] + "' is not an integer >= -1", raw);
    log.records.push_back(r);
  }
  if (in.bad()) return makeError(ErrorCode::kIo, src + ": read error");
  return log;
}

Result<LandmarkLog> readLandmarkLog(const std::string& path) {
  std::ifstream f(path);
  if (!f) return makeError(ErrorCode::kNotFound, "cannot open landmark log " + path, path);
  return parseLandmarkLog(f, path);
}

void writeLandmarkLog(std::ostream& out, const LandmarkLog& log, const std::string& comment) {
  out << "bisnav landmark log v1\n";
  if (!comment.empty()) out << "# " << comment << "\n";
  out << std::setprecision(10);
  for (const auto& r : log.records) {
    switch (r.kind) {
      case LogRecordKind::kOdom: out << "odom " << r.t << ' ' << r.a << ' ' << r.b << ' ' << r.c << '\n'; break;
      case LogRecordKind::kObs: out << "obs " << r.t << ' ' << r.a << ' ' << r.b << ' ' << r.id << '\n'; break;
      case LogRecordKind::kTruth: out << "truth " << r.t << ' ' << r.a << ' ' << r.b << ' ' << r.c << '\n'; break;
      case LogRecordKind::kTruthLandmark: out << "truth_landmark " << r.id << ' ' << r.a << ' ' << r.b << '\n'; break;
    }
  }
}

Result<LandmarkLog> convertVictoriaGtsam(std::istream& in, const std::string& src) {
  LandmarkLog log;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    std::istringstream ss(raw);
    std::string kind;
    if (!(ss >> kind)) continue;
    std::vector<std::string> tok;
    for (std::string w; ss >> w;) tok.push_back(w);
    LogRecord r;
    r.line = line;
    int i = 0, j = 0;
    double v[3];
    if (kind == "ODOMETRY" || kind == "LANDMARK") {
      if (tok.size() < 5 || !parseInt(tok[0], i) || !parseInt(tok[1], j))
        return lineError(src, line, kind + " needs two integer ids and the measurement", raw);
      const std::size_t nv = kind == "ODOMETRY" ? 3 : 2;
      for (std::size_t q = 0; q < nv; ++q)
        if (!parseDouble(tok[2 + q], v[q])) return lineError(src, line, "column " + std::to_string(q + 4) + " is not a finite number", raw);
      if (kind == "ODOMETRY") {
        r.kind = LogRecordKind::kOdom;
        r.t = j;
        r.a = v[0];
        r.b = v[1];
        r.c = v[2];
      } else {
        r.kind = LogRecordKind::kObs;
        r.t = i;
        r.a = v[0];
        r.b = v[1];
        r.id = j;
      }
      log.records.push_back(r);
    } else {
      return lineError(src, line, "unknown record '" + kind + "' (expected ODOMETRY or LANDMARK)", raw);
    }
  }
  return log;
}

Result<ReplayReport> replayLandmarkLog(const LandmarkLog& log, const ReplayOptions& opt) {
  ReplayReport rep;
  // Events ordered by time; at equal time odometry first (obs refer to the pose after odom <= t).
  struct Ev {
    double t;
    int type;  // 0 odom, 1 obs
    std::size_t seq;
  };
  std::vector<Ev> ev;
  std::map<double, Pose2> truth;
  std::map<int, Vec2> truth_lm;
  double max_range = 0.0;
  for (std::size_t k = 0; k < log.records.size(); ++k) {
    const auto& r = log.records[k];
    if (r.kind == LogRecordKind::kOdom) ev.push_back({r.t, 0, k});
    if (r.kind == LogRecordKind::kObs) {
      ev.push_back({r.t, 1, k});
      max_range = std::max(max_range, std::hypot(r.a, r.b));
    }
    if (r.kind == LogRecordKind::kTruth) truth[r.t] = Pose2{r.a, r.b, r.c};
    if (r.kind == LogRecordKind::kTruthLandmark) truth_lm[r.id] = Vec2(r.a, r.b);
  }
  std::stable_sort(ev.begin(), ev.end(), [](const Ev& a, const Ev& b) { return a.t < b.t || (a.t == b.t && a.type < b.type); });
  SlamOptions so;
  so.use_ids = !opt.ignore_ids;
  so.sensor_range_m = max_range > 0 ? max_range : so.sensor_range_m;
  so.new_landmark_clearance_m = std::max(so.new_landmark_clearance_m, 2.0 * opt.obs_sigma);
  auto slam = makeLandmarkSlam(opt.filter, so);
  rep.filter = slam->name();
  // The map frame is the vehicle frame at the start, or the first truth pose when there is one.
  const Pose2 start = truth.empty() ? Pose2{} : truth.begin()->second;
  rep.has_truth = !truth.empty();
  rep.has_truth_landmarks = !truth_lm.empty();
  slam->reset(start);
  const OdometryNoise noise{opt.odom_sigma, opt.odom_sigma, 0.05, 1e-4, 1e-5};
  const Eigen::Matrix2d obs_cov = Eigen::Matrix2d::Identity() * opt.obs_sigma * opt.obs_sigma;
  AssociationScorer scorer;
  std::vector<double> ms;
  std::vector<Pose2> est_at_truth, truth_at;
  for (std::size_t e = 0; e < ev.size();) {
    const double t = ev[e].t;
    while (e < ev.size() && ev[e].t == t && ev[e].type == 0) {
      const auto& r = log.records[ev[e].seq];
      const Pose2 d{r.a, r.b, r.c};
      slam->predict(d, odometryCovariance(d, noise));
      ++e;
    }
    std::vector<LandmarkObservation> obs;
    std::vector<int> true_ids;
    while (e < ev.size() && ev[e].t == t && ev[e].type == 1) {
      const auto& r = log.records[ev[e].seq];
      obs.push_back({Vec2(r.a, r.b), obs_cov, opt.ignore_ids ? -1 : r.id});
      true_ids.push_back(r.id);
      ++e;
    }
    if (!obs.empty()) {
      const std::size_t landmarks_before = slam->map().landmarks.size();
      (void)landmarks_before;
      const auto t0 = std::chrono::steady_clock::now();
      const SlamUpdateInfo u = slam->update(obs);
      ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      ++rep.updates;
      rep.observations += obs.size();
      // Which assignments created a landmark this update: ids not assigned before.
      for (std::size_t i = 0; i < obs.size(); ++i) {
        if (true_ids[i] < 0) continue;
        const bool fresh = u.assigned[i] >= 0 && scorer.trueIdOf(u.assigned[i]) < 0;
        scorer.add(true_ids[i], u.assigned[i], fresh);
      }
    }
    rep.trajectory.emplace_back(t, slam->pose());
    const auto it = truth.find(t);
    if (it != truth.end()) {
      est_at_truth.push_back(slam->pose());
      truth_at.push_back(it->second);
    }
  }
  rep.poses = rep.trajectory.size();
  rep.map = slam->map();
  rep.landmarks = rep.map.landmarks.size();
  if (!est_at_truth.empty()) {
    const TrajectoryError te = trajectoryError(est_at_truth, truth_at, true);
    rep.ate_rms_m = te.rms_m;
    rep.ate_max_m = te.max_m;
    rep.heading_rms_deg = deg(te.heading_rms_rad);
  }
  if (!truth_lm.empty()) {
    std::vector<Vec2> a, b;
    for (const auto& l : rep.map.landmarks) {
      const int tid = opt.ignore_ids ? scorer.trueIdOf(l.id) : l.id;
      const auto it = truth_lm.find(tid);
      if (it == truth_lm.end()) continue;
      a.push_back(l.p);
      b.push_back(it->second);
    }
    rep.landmark_rms_m = alignedRms(a, b, true);
  }
  rep.association_precision = scorer.score().precision();
  rep.association_recall = scorer.score().recall();
  if (!ms.empty()) {
    std::sort(ms.begin(), ms.end());
    rep.update_ms_p50 = ms[ms.size() / 2];
    rep.update_ms_p99 = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(ms.size())))];
  }
  return rep;
}

}  // namespace bisnav
