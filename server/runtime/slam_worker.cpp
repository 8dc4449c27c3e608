// bisnavd's SLAM worker (see slam_worker.hpp).
#include "server/runtime/slam_worker.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <vector>
#include <utility>
#include <cmath>

#include "navigation/kinematics/vehicle_model.hpp"
#include "navigation/mapping/obstacle_map.hpp"
#include "navigation/perception/landmark_extractor.hpp"
#include "navigation/slam/landmark_slam.hpp"
#include "navigation/slam/odometry_prediction.hpp"
#include "server/runtime/odometry_history.hpp"
#include "server/runtime/scan_observations.hpp"
#include "server/runtime/thread_priority.hpp"

namespace bisnav {

namespace {
struct Item {
  double t = 0.0;
  OdometrySample odometry;
  Pose2 odom;
  std::shared_ptr<const LaserScan> scan;
};
}  // namespace

struct SlamWorker::Impl {
  Impl(std::shared_ptr<const VehicleModel> m, const SlamWorkerOptions& o, const Pose2& mfo)
      : model(std::move(m)),
        opt(o),
        odo(model->wheelbase(), [mm = model](double phi) { return mm->rearSteer(phi); }) {
    ring.resize(std::max<std::size_t>(1, opt.queue_max));
    SlamOptions so;
    so.sensor_range_m = opt.sensor_range_m;
    slam = makeLandmarkSlam(opt.filter, so);
    slam->setMode(SlamMode::kLocalisation);
    extract.reflector_radius = opt.reflector_radius;
    est.map_from_odom = mfo;
    est.initialized = true;  // the backend's start pose is known (sim) until told otherwise
    pending_pose = mfo;      // applied at the first item (odom pose unknown until then)
    thread = std::thread([this] { loop(); });
  }
  ~Impl() {
    {
      std::lock_guard lk(mu);
      stop = true;
    }
    cv.notify_all();
    thread.join();
  }

  // ---- worker thread state (only the worker touches these, except under mu where noted)
  std::shared_ptr<const VehicleModel> model;
  SlamWorkerOptions opt;
  std::unique_ptr<LandmarkSlam> slam;
  OdometryIntegrator odo;
  ExtractorOptions extract;
  std::unique_ptr<ObstacleMap> building;  // guarded by mu while swapped
  bool have_odom = false;
  Pose2 last_odom;
  OdometryHistory history;  // (t, odom pose) of the last ticks
  double last_assoc_t = -1e9;

  // ---- shared (mu: priority-inheriting, the control thread posts under it while this worker runs
  // at a lower priority; a fixed ring, so post() does not allocate)
  mutable PiMutex mu;
  std::condition_variable_any cv, idle_cv;
  std::vector<Item> ring;  // capacity opt.queue_max, sized at construction
  std::size_t head = 0, count = 0;
  bool busy = false, stop = false;
  SlamEstimate est;
  // Requests applied by the worker at its next item (mu).
  std::optional<Pose2> pending_pose;  // set as map_from_odom (pose given in the odom frame of the item)
  std::optional<Pose2> pending_map_pose;  // pose of R in the map, applied at the next item
  std::optional<LandmarkMap> pending_map;
  bool pending_start_mapping = false;
  bool want_reloc = false;
  std::optional<Result<Pose2>> reloc_result;
  std::thread thread;

  void loop() {
    for (;;) {
      Item it;
      {
        std::unique_lock lk(mu);
        busy = false;
        idle_cv.notify_all();
        cv.wait(lk, [this] { return stop || count > 0; });
        if (stop) return;
        it = std::move(ring[head]);
        ring[head] = Item{};
        head = (head + 1) % ring.size();
        --count;
        busy = true;
      }
      process(it);
    }
  }

  void process(const Item& it) {
    // Apply pending requests (taken under the lock, executed here: the filter has one owner).
    std::optional<Pose2> set_map_pose, set_mfo;
    std::optional<LandmarkMap> new_map;
    bool start_mapping = false, reloc = false;
    {
      std::lock_guard lk(mu);
      set_mfo.swap(pending_pose);
      set_map_pose.swap(pending_map_pose);
      new_map.swap(pending_map);
      start_mapping = std::exchange(pending_start_mapping, false);
      reloc = want_reloc;
    }
    odo.add(it.odometry);
    Eigen::Matrix3d q_cov;
    (void)odo.take(&q_cov);
    if (have_odom) {
      const Pose2 delta = last_odom.inverse() * it.odom;
      slam->predict(delta, q_cov);
    }
    have_odom = true;
    last_odom = it.odom;
    history.push(it.t, it.odom);

    if (set_mfo) slam->setPose(*set_mfo * it.odom, Eigen::Matrix3d::Identity() * 1e-4);
    if (set_map_pose) slam->setPose(*set_map_pose, Eigen::Matrix3d::Identity() * 1e-4);
    if (start_mapping) {
      const Pose2 here = slam->pose();
      slam->reset(here);
      slam->setMode(SlamMode::kMapping);
      auto m = std::make_unique<ObstacleMap>(
          ObstacleMapOptions{opt.map_resolution, 0.7, 0.4, 0.12, 0.9, 0.5, opt.obstacle_range, opt.no_return_free_m});
      std::lock_guard lk(mu);
      building = std::move(m);
      est.mapping = true;
    }
    if (new_map) {
      slam->loadMap(*new_map);
      slam->setMode(SlamMode::kLocalisation);
    }

    double score = -1.0;
    double update_ms = -1.0;
    if (it.scan) {
      const auto t0 = std::chrono::steady_clock::now();
      const Pose2 now_from_stamp = it.odom.inverse() * history.at(it.scan->stamp).value_or(it.odom);
      auto ex = extractReflectors(*it.scan, extract);
      if (ex.ok()) {
        std::vector<LandmarkObservation> obs;
        appendObservations(ex->landmarks, now_from_stamp, obs);
        if (reloc) {
          auto r = slam->relocalise(obs);
          std::lock_guard lk(mu);
          want_reloc = false;
          reloc_result = r ? Result<Pose2>(r->map_from_vehicle) : Result<Pose2>(r.error());
          if (r) est.initialized = true;
          idle_cv.notify_all();
        }
        const SlamUpdateInfo info = slam->update(obs);
        if (info.matched > 0) last_assoc_t = it.t;
        const double frac = info.observed > 0 ? static_cast<double>(info.matched) / info.observed : 0.0;
        score = std::clamp(frac * (info.quality > 0.0 ? info.quality : 1.0), 0.0, 1.0);
      }
      ObstacleMap* m = nullptr;
      {
        std::lock_guard lk(mu);
        m = building.get();
      }
      if (m) m->insertScan(*it.scan, slam->pose() * now_from_stamp.inverse());
      update_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    const LandmarkMap lm = it.scan ? slam->map() : LandmarkMap{};
    std::lock_guard lk(mu);
    est.map_from_odom = slam->pose() * it.odom.inverse();
    if (score >= 0.0) est.score = score, ++est.updates;
    if (it.t - last_assoc_t > opt.score_timeout_s && slam->mode() == SlamMode::kLocalisation) est.score = 0.0;
    if (update_ms >= 0.0) est.last_update_ms = update_ms;
    if (it.scan) est.landmarks = static_cast<int>(lm.landmarks.size());
  }

  void waitIdle(double timeout_s) {
    std::unique_lock lk(mu);
    idle_cv.wait_for(lk, std::chrono::duration<double>(timeout_s), [this] {
      return count == 0 && !busy && !pending_start_mapping && !pending_map && !pending_pose && !pending_map_pose;
    });
  }
};

SlamWorker::SlamWorker(std::shared_ptr<const VehicleModel> model, const SlamWorkerOptions& options, const Pose2& map_from_odom)
    : impl_(std::make_unique<Impl>(std::move(model), options, map_from_odom)) {}

SlamWorker::~SlamWorker() = default;

void SlamWorker::post(double t, const OdometrySample& odometry, const Pose2& odom_from_vehicle,
                      std::shared_ptr<const LaserScan> scan) {
  {
    std::lock_guard lk(impl_->mu);
    Impl& w = *impl_;
    if (w.count == w.ring.size()) {  // full: drop the oldest
      w.head = (w.head + 1) % w.ring.size();
      --w.count;
      ++w.est.dropped;
    }
    w.ring[(w.head + w.count) % w.ring.size()] = Item{t, odometry, odom_from_vehicle, std::move(scan)};
    ++w.count;
  }
  impl_->cv.notify_one();
}

SlamEstimate SlamWorker::estimate() const {
  std::lock_guard lk(impl_->mu);
  return impl_->est;
}

void SlamWorker::startMapping() {
  std::lock_guard lk(impl_->mu);
  impl_->pending_start_mapping = true;
}

Result<MappingOutput> SlamWorker::finishMapping() {
  impl_->waitIdle(5.0);
  // The worker is idle (or timed out): take the map under the lock; the filter's map is read by
  // a request the worker would otherwise own, so drain once more after marking.
  std::unique_ptr<ObstacleMap> built;
  {
    std::lock_guard lk(impl_->mu);
    built = std::move(impl_->building);
    impl_->est.mapping = false;
  }
  if (!built || built->empty()) return makeError(ErrorCode::kConflict, "nothing mapped yet: drive with teleop while mapping");
  MappingOutput out;
  out.obstacles = built->toGrid();
  {
    // Landmarks: the worker is idle and nothing can be processed while we hold the lock with an
    // empty queue check; the control thread may push meanwhile, so hold the lock during the copy.
    std::unique_lock lk(impl_->mu);
    impl_->idle_cv.wait_for(lk, std::chrono::seconds(2), [this] { return !impl_->busy; });
    out.landmarks = impl_->slam->map();
    impl_->slam->setMode(SlamMode::kLocalisation);
  }
  return out;
}

void SlamWorker::abortMapping() {
  impl_->waitIdle(5.0);
  std::lock_guard lk(impl_->mu);
  impl_->building.reset();
  impl_->est.mapping = false;
  impl_->pending_map = LandmarkMap{};  // discard the half-built landmarks
}

void SlamWorker::localise(const LandmarkMap& map, const std::optional<Pose2>& map_pose) {
  std::lock_guard lk(impl_->mu);
  impl_->pending_map = map;
  if (map_pose) impl_->pending_map_pose = *map_pose;
  impl_->est.initialized = map_pose.has_value() || impl_->est.initialized;
}

void SlamWorker::setPose(const Pose2& map_pose) {
  std::lock_guard lk(impl_->mu);
  impl_->pending_map_pose = map_pose;
  impl_->est.initialized = true;
}

Result<Pose2> SlamWorker::relocalise(double timeout_s) {
  std::unique_lock lk(impl_->mu);
  impl_->reloc_result.reset();
  impl_->want_reloc = true;
  const bool done = impl_->idle_cv.wait_for(lk, std::chrono::duration<double>(timeout_s),
                                            [this] { return impl_->reloc_result.has_value(); });
  impl_->want_reloc = false;
  if (!done) return makeError(ErrorCode::kTimeout, "relocalisation: no scan with reflectors within the timeout");
  auto r = std::move(*impl_->reloc_result);
  impl_->reloc_result.reset();
  return r;
}

}  // namespace bisnav
