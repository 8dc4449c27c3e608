// `bisnav slam replay|convert` (issue 4 §5).
//   bisnav slam replay <log> [--filter gpf|ekf] [--ignore-ids] [--odom-sigma s] [--obs-sigma s]
//                      [--out traj.csv] [--json]
//   bisnav slam convert --from victoria-gtsam <file> [--out <log>]   (stdout when no --out)
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "navigation/slam/slam_metrics.hpp"
#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/runtime/landmark_log.hpp"

namespace bisnav::cli {
namespace {

constexpr const char* kUsage =
    "usage: bisnav slam replay <log> [--filter gpf|ekf] [--ignore-ids] [--odom-sigma m_per_m] [--obs-sigma m]\n"
    "                          [--out traj.csv] [--json]\n"
    "       bisnav slam convert --from victoria-gtsam <file> [--out <log>]\n";

nlohmann::json reportJson(const ReplayReport& r) {
  nlohmann::json j;
  j["filter"] = r.filter;
  j["poses"] = r.poses;
  j["landmarks"] = r.landmarks;
  j["observations"] = r.observations;
  if (r.has_truth) {
    j["ate_rms_m"] = r.ate_rms_m;
    j["ate_max_m"] = r.ate_max_m;
    j["heading_rms_deg"] = r.heading_rms_deg;
  }
  if (r.has_truth_landmarks) j["landmark_rms_m"] = r.landmark_rms_m;
  j["association_precision"] = r.association_precision;
  j["association_recall"] = r.association_recall;
  j["update_ms_p50"] = r.update_ms_p50;
  j["update_ms_p99"] = r.update_ms_p99;
  return j;
}

int replay(int argc, char** argv) {
  Args a(argc, argv, {"ignore-ids", "json"});
  a.allowOnly({"filter", "ignore-ids", "odom-sigma", "obs-sigma", "out", "json"});
  if (a.positional().size() != 1) throw UsageError("slam replay takes exactly one log file");
  ReplayOptions o;
  const auto f = parseSlamFilterType(a.str("filter", "gpf"));
  if (!f.ok()) throw UsageError("--filter: " + f.error().message);
  o.filter = *f;
  o.ignore_ids = a.flag("ignore-ids");
  o.odom_sigma = a.num("odom-sigma", o.odom_sigma);
  o.obs_sigma = a.num("obs-sigma", o.obs_sigma);
  if (!(o.odom_sigma > 0) || !(o.obs_sigma > 0)) throw UsageError("--odom-sigma and --obs-sigma must be > 0");
  const auto log = readLandmarkLog(a.positional()[0]);
  if (!log.ok()) {
    std::fprintf(stderr, "bisnav slam replay: %s\n", log.error().toString().c_str());
    return 1;
  }
  const auto rep = replayLandmarkLog(*log, o);
  if (!rep.ok()) {
    std::fprintf(stderr, "bisnav slam replay: %s\n", rep.error().toString().c_str());
    return 1;
  }
  nlohmann::json j = reportJson(*rep);
  if (o.ignore_ids) {
    // How far the trajectory without ids is from the run with ids (same filter), after alignment.
    ReplayOptions with = o;
    with.ignore_ids = false;
    const auto ref = replayLandmarkLog(*log, with);
    if (ref.ok()) {
      std::vector<Pose2> a1, b1;
      for (std::size_t i = 0; i < std::min(rep->trajectory.size(), ref->trajectory.size()); ++i) {
        a1.push_back(rep->trajectory[i].second);
        b1.push_back(ref->trajectory[i].second);
      }
      const TrajectoryError te = trajectoryError(a1, b1, false);
      j["vs_ids"] = {{"rms_m", te.rms_m}, {"max_m", te.max_m}, {"final_m", a1.empty() ? 0.0 : (a1.back().translation() - b1.back().translation()).norm()},
                     {"landmarks_with_ids", ref->landmarks}};
    }
  }
  if (a.has("out")) {
    std::ofstream out(a.str("out"));
    if (!out) {
      std::fprintf(stderr, "bisnav slam replay: cannot write %s\n", a.str("out").c_str());
      return 1;
    }
    out << "t,x,y,theta\n";
    out.precision(10);
    for (const auto& [t, p] : rep->trajectory) out << t << ',' << p.x << ',' << p.y << ',' << p.theta << '\n';
  }
  if (a.flag("json")) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s\n", j.dump(2).c_str());
  }
  return 0;
}

int convert(int argc, char** argv) {
  Args a(argc, argv, {});
  a.allowOnly({"from", "out"});
  if (a.str("from") != "victoria-gtsam") throw UsageError("--from: only 'victoria-gtsam' is supported");
  if (a.positional().size() != 1) throw UsageError("slam convert takes exactly one input file");
  const std::string in_path = a.positional()[0];
  std::ifstream in(in_path);
  if (!in) {
    std::fprintf(stderr, "bisnav slam convert: cannot open %s\n", in_path.c_str());
    return 1;
  }
  const auto log = convertVictoriaGtsam(in, in_path);
  if (!log.ok()) {
    std::fprintf(stderr, "bisnav slam convert: %s\n", log.error().toString().c_str());
    return 1;
  }
  const std::string comment = "converted from " + in_path + " (GTSAM Victoria Park); t = pose index";
  if (a.has("out")) {
    std::ofstream out(a.str("out"));
    if (!out) {
      std::fprintf(stderr, "bisnav slam convert: cannot write %s\n", a.str("out").c_str());
      return 1;
    }
    writeLandmarkLog(out, *log, comment);
  } else {
    writeLandmarkLog(std::cout, *log, comment);
  }
  return 0;
}

}  // namespace

int cmdSlam(int argc, char** argv) {
  try {
    if (argc < 2) throw UsageError("slam needs a sub-command: replay | convert");
    const std::string sub = argv[1];
    if (sub == "replay") return replay(argc - 1, argv + 1);
    if (sub == "convert") return convert(argc - 1, argv + 1);
    if (sub == "--help" || sub == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    throw UsageError("unknown slam sub-command '" + sub + "'");
  } catch (const UsageError& e) {
    std::fprintf(stderr, "bisnav slam: %s\n%s", e.what(), kUsage);
    return 2;
  }
}

}  // namespace bisnav::cli
