#pragma once
// Moving-obstacle tracks from laser scans, and the constant-velocity prediction that shortens a
// sector's effective distance when a pedestrian is closing in (beyond the paper: its future work
// "use the observed motion of pedestrians").
//
// Per scan: beams are clustered by the gap between consecutive end points (cluster_gap); clusters wider
// than max_cluster_width are walls/cars and not tracked. Cluster centroids (map frame) are associated to
// tracks by nearest neighbour within gate; each track runs an alpha-beta filter (constant velocity).
// A track is confirmed after min_hits updates and deleted after max_missed scans without a match.
//
// Prediction (shortenSectors): for every confirmed track moving faster than moving_speed, with position p
// and velocity w in the laser frame (only the pedestrian's own motion: the car's motion is the
// avoidance's business), the points q(t) = p + w t where the pedestrian will be, at
// t = horizon_s k / prediction_samples (k = 1..prediction_samples) and at his closest approach to the
// laser t* = clamp(-w.p / |w|^2, 0, horizon_s), each give the sector containing q(t) min(D, max(min_distance, |q(t)|)).
// A pedestrian heading at the laser thus shortens his own sector to his range at the horizon (when he
// gets there sooner: the sectors he passes the laser in to his distance from it, min_distance if he walks
// into it), one passing beside the car only the sectors he will cross, at the ranges he will be at (session 6: the former radial rule |p| - c min(horizon_s, ttc), c = -w.p/|p|, put a
// passer-by walking 1 m beside the car at min_distance straight ahead and stopped the car for every
// pedestrian streaming past it: citr_front). min_ttc_s (telemetry) is still |p| / c over the closing tracks.
// Disabled (options.predict = false) the distances are left unchanged, for comparison.
//
// Capacity is fixed at construction (max_points, max_tracks): update() never allocates.
// Frames: map (tracks), laser / vehicle (sectors). Not thread-safe (one instance in the control loop).
#include <cstdint>
#include <vector>

#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"
#include "navigation/perception/sectors.hpp"

namespace bisnav {

struct TrackerOptions {
  bool predict = true;
  double cluster_gap = 0.35;        // m
  double max_cluster_width = 1.2;   // m
  int min_cluster_points = 2;
  double gate = 1.0;                // m
  double alpha = 0.5, beta = 0.25;  // alpha-beta filter gains
  int min_hits = 3;
  int max_missed = 4;
  double moving_speed = 0.3;        // m/s
  double max_speed = 3.0;           // m/s, velocity estimates are clamped to this
  double horizon_s = 1.5;           // s
  int prediction_samples = 6;       // points on the predicted path over the horizon (0.25 s apart by default)
  double min_distance = 0.05;       // m
  int max_points = 2048;
  int max_tracks = 64;
  std::uint32_t first_id = 1;       // ids count up from here (a second laser's tracker keeps its ids apart)
};

struct Track {
  std::uint32_t id = 0;
  Vec2 position = Vec2::Zero();  // m, map frame
  Vec2 velocity = Vec2::Zero();  // m/s, map frame
  double stamp = 0.0;            // s, last update
  int hits = 0, missed = 0;
  bool confirmed() const { return hits > 0; }
};

struct PredictionSummary {
  int moving_tracks = 0;
  double min_ttc_s = 1e9;   // s, smallest time to collision among closing tracks
  int shortened = 0;        // sectors whose distance was shortened
};

class MovingObstacleTracker {
 public:
  explicit MovingObstacleTracker(const TrackerOptions& options = {});

  // map_from_vehicle: the car's pose when the scan was taken.
  void update(const LaserScan& scan, const Pose2& map_from_vehicle);
  // Shortens `sectors` in place (see the header comment); returns what it did.
  PredictionSummary shortenSectors(SectorDistances& sectors, const SectorOptions& sector_options,
                                   const Pose2& map_from_vehicle, const Pose2& vehicle_from_laser) const;

  // Confirmed tracks (hits >= min_hits); the storage is owned by the tracker.
  int trackCount() const { return static_cast<int>(tracks_.size()); }
  const Track& track(int i) const { return tracks_[static_cast<std::size_t>(i)]; }
  bool isConfirmed(const Track& t) const { return t.hits >= opt_.min_hits; }
  bool isMoving(const Track& t) const { return isConfirmed(t) && t.velocity.norm() > opt_.moving_speed; }
  const TrackerOptions& options() const { return opt_; }
  void setPredict(bool on) { opt_.predict = on; }

 private:
  TrackerOptions opt_;
  std::vector<Vec2> points_;      // capacity max_points
  std::vector<Vec2> centroids_;   // capacity max_points / min_cluster_points
  std::vector<std::uint8_t> used_;
  std::vector<Track> tracks_;     // capacity max_tracks
  std::vector<std::uint8_t> matched_;
  std::uint32_t next_id_ = 1;
  double last_stamp_ = -1.0;
};

}  // namespace bisnav
