// The "mapping" scenario driver (see mapping_driver.hpp).
#include "server/runtime/mapping_driver.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

#include "drivers/sim/world.hpp"
#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/mapping/obstacle_map.hpp"
#include "navigation/perception/landmark_extractor.hpp"
#include "navigation/slam/landmark_slam.hpp"
#include "navigation/slam/odometry_prediction.hpp"
#include "server/runtime/manual_driver.hpp"
#include "server/runtime/map_store.hpp"
#include "server/runtime/odometry_history.hpp"
#include "server/runtime/yaml_view.hpp"
#include "server/runtime/scan_observations.hpp"

namespace bisnav {
namespace {

struct MappingConfig {
  SlamFilterType filter = SlamFilterType::kGpf;
  bool compare = true;
  double resolution = 0.05;
  double obstacle_range = 12.0;
  double reflector_radius = 0.05;
  std::string save_map;
  std::string map_name = "map";
};

struct ErrStats {
  double pos_max = 0, pos_ss = 0, head_max = 0;
  std::size_t n = 0;
  void add(const Pose2& est, const VehicleState& truth) {
    const double d = std::hypot(est.x - truth.x, est.y - truth.y);
    pos_max = std::max(pos_max, d);
    pos_ss += d * d;
    head_max = std::max(head_max, std::abs(angleDiff(est.theta, truth.theta)));
    ++n;
  }
  nlohmann::json json() const {
    return {{"pos_err_max_m", pos_max}, {"pos_err_rms_m", n ? std::sqrt(pos_ss / static_cast<double>(n)) : 0.0},
            {"heading_err_max_deg", deg(head_max)}};
  }
};

class MappingDriver final : public ScenarioDriver {
 public:
  MappingDriver(std::unique_ptr<ManualDriver> manual, MappingConfig cfg, const DriverContext& ctx)
      : manual_(std::move(manual)),
        cfg_(std::move(cfg)),
        model_(ctx.model),
        odo_(ctx.model->wheelbase(), [m = ctx.model](double phi) { return m->rearSteer(phi); }),
        map_(ObstacleMapOptions{cfg_.resolution, 0.7, 0.4, 0.12, 0.9, 0.5, cfg_.obstacle_range, cfg_.obstacle_range}) {
    SlamOptions so;
    so.sensor_range_m = 25.0;
    primary_ = makeLandmarkSlam(cfg_.filter, so);
    if (cfg_.compare)
      other_ = makeLandmarkSlam(cfg_.filter == SlamFilterType::kGpf ? SlamFilterType::kEkf : SlamFilterType::kGpf, so);
    const Pose2 start = ctx.initial_state.pose();  // the map frame is the true start frame
    primary_->reset(start);
    if (other_) other_->reset(start);
    for (const auto& c : ctx.world.spec().cylinders)
      if (c.kind == sim::ObstacleKind::kReflector) true_reflectors_.push_back(c.centre);
    extract_.reflector_radius = cfg_.reflector_radius;
  }

  void observeTruth(const DriverTruth& truth) override {
    truth_ = truth.state;
    manual_->observeTruth(truth);
  }

  Command tick(const DriverTickInput& in) override {
    odo_.add(in.odometry);
    Eigen::Matrix3d q;
    const Pose2 d = odo_.take(&q);
    odom_pose_ = odom_pose_ * d;
    history_.push(in.t, odom_pose_);
    primary_->predict(d, q);
    if (other_) other_->predict(d, q);
    if (in.scan) processScan(*in.scan, in.t);
    primary_err_.add(primary_->pose(), truth_);
    if (other_) other_err_.add(other_->pose(), truth_);
    return manual_->tick(in);
  }

  bool finished() const override { return manual_->finished(); }

  void addTickLog(nlohmann::json& line) const override {
    const Pose2 p = primary_->pose();
    line["slam"] = {std::round(p.x * 1e4) / 1e4, std::round(p.y * 1e4) / 1e4, std::round(p.theta * 1e5) / 1e5};
    manual_->addTickLog(line);
  }

  void addMetrics(nlohmann::json& m) const override {
    manual_->addMetrics(m);
    m["localisation"] = primary_err_.json();
    m["localisation"]["filter"] = primary_->name();
    if (other_) m["localisation_" + other_->name()] = other_err_.json();
    m["landmarks"] = landmarkMetrics(*primary_);
    if (other_) m["landmarks_" + other_->name()] = landmarkMetrics(*other_);
    m["obstacle_map"] = {{"cells", map_.leafCount()}, {"bytes", map_.memoryBytes()}};
    m["warnings"] = {{"scans_skipped", scans_skipped_}, {"scans", scans_}};
    m["slam_update_ms_max"] = 0;  // wall time is not deterministic: see bench_slam for timings
    if (!cfg_.save_map.empty()) {
      StoredMap sm;
      const std::string stem = std::filesystem::path(cfg_.save_map).stem().string();
      sm.meta.id = validMapId(stem) ? stem : "map";
      sm.meta.name = cfg_.map_name;
      sm.meta.version = 1;
      sm.meta.created = "sim";  // deterministic runs: no wall time in the file
      sm.landmarks = primary_->map();
      sm.obstacles = map_.toGrid();
      const Status st = saveMapFile(cfg_.save_map, sm);
      m["map_saved"] = st.ok() ? nlohmann::json(cfg_.save_map) : nlohmann::json(st.error().toString());
    }
  }

 private:
  void processScan(const LaserScan& scan, double /*t*/) {
    ++scans_;
    const Pose2 now_from_stamp = odom_pose_.inverse() * history_.at(scan.stamp).value_or(odom_pose_);
    auto ex = extractReflectors(scan, extract_);
    if (!ex.ok()) {
      ++scans_skipped_;
      return;
    }
    std::vector<LandmarkObservation> obs;
    appendObservations(ex->landmarks, now_from_stamp, obs);
    primary_->update(obs);
    if (other_) other_->update(obs);
    map_.insertScan(scan, primary_->pose() * now_from_stamp.inverse());
  }

  nlohmann::json landmarkMetrics(const LandmarkSlam& slam) const {
    const LandmarkMap lm = slam.map();
    double ss = 0.0;
    std::size_t n = 0;
    for (const auto& l : lm.landmarks) {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& t : true_reflectors_) best = std::min(best, (l.p - t).norm());
      if (best < 1.0) {
        ss += best * best;
        ++n;
      }
    }
    return {{"mapped", lm.landmarks.size()}, {"true", true_reflectors_.size()}, {"matched", n},
            {"map_rms_m", n ? std::sqrt(ss / static_cast<double>(n)) : 0.0}};
  }

  std::unique_ptr<ManualDriver> manual_;
  MappingConfig cfg_;
  std::shared_ptr<const VehicleModel> model_;
  OdometryIntegrator odo_;
  Pose2 odom_pose_;
  OdometryHistory history_;  // own odometry poses of the last ticks
  std::unique_ptr<LandmarkSlam> primary_, other_;
  ObstacleMap map_;
  ExtractorOptions extract_;
  std::vector<Vec2> true_reflectors_;
  VehicleState truth_;
  ErrStats primary_err_, other_err_;
  std::size_t scans_ = 0, scans_skipped_ = 0;
};

Result<ScenarioDriverPtr> makeMappingDriver(const DriverContext& ctx, const std::string& save_override) {
  return toResult([&]() -> ScenarioDriverPtr {
    const YamlView& b = ctx.config;
    b.rejectUnknown({"type", "route_from", "manual", "speed", "filter", "compare_ekf", "resolution", "obstacle_range",
                     "reflector_radius", "save_map", "map_name"});
    MappingConfig cfg;
    cfg.filter = b.oneOf("filter", "gpf", {"gpf", "ekf"}) == "ekf" ? SlamFilterType::kEkf : SlamFilterType::kGpf;
    cfg.compare = b.boolean("compare_ekf", true);
    cfg.resolution = b.number("resolution", 0.05, 0.01, 1.0);
    cfg.obstacle_range = b.number("obstacle_range", 12.0, 1.0, 100.0);
    cfg.reflector_radius = b.number("reflector_radius", 0.05, 0.005, 1.0);
    cfg.save_map = save_override.empty() ? b.string("save_map", "") : save_override;
    cfg.map_name = b.string("map_name", "map");
    ManualDriverConfig mc;
    if (b.has("route_from")) {
      const std::string file = (std::filesystem::path(ctx.scenario_dir) / b.string("route_from")).string();
      const YamlView other = YamlView::loadFile(file);
      const YamlView drv = other.child("scenario").child("driver");
      mc = parseManualDriverConfig(drv);
    } else {
      mc = parseManualDriverConfig(b.child("manual"));
    }
    if (b.has("speed")) mc.speed = b.number("speed", 0.1, ctx.model->params().limits.v_max);
    return std::make_unique<MappingDriver>(std::make_unique<ManualDriver>(mc, ctx.model), cfg, ctx);
  });
}

}  // namespace

void registerMappingDriver(const std::string& save_map_override) {
  registerScenarioDriver("mapping", [save_map_override](const DriverContext& ctx) { return makeMappingDriver(ctx, save_map_override); });
}

int prepareSimMappingArgs(int argc, char** argv) {
  std::string save;
  int out = 0;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--save-map") == 0 && i + 1 < argc) {
      save = argv[++i];
      continue;
    }
    argv[out++] = argv[i];
  }
  registerMappingDriver(save);
  return out;
}

}  // namespace bisnav
