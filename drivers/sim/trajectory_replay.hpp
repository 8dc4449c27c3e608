#pragma once
// Replay of recorded pedestrian trajectories (issue 3 §5):
//  * ETH/UCY text (Social-LSTM/Trajectron splits): `frame ped x y` per line (tab/space separated,
//    metres). The time per frame-id unit is given per file (seconds_per_frame): 0.04 s for UCY and
//    hotel (0.4 s per 10 frame ids); 0.0667 s for biwi_eth.txt, which was resampled from 6-frame
//    annotations onto a 10-frame grid (see ../shared/data/SOURCES.md §1a).
//  * CITR/DUT CSV: header `id,frame,label,x_est,y_est,vx_est,vy_est` (frame rate given, e.g. 29.97).
// Rows may come in any order (they are sorted per pedestrian by time); a duplicated (ped, frame)
// is rejected naming both lines. Malformed text names file, line and column.
//
// A ReplayCrowd places a TrajectorySet into the world by p_map = offset + R(rotation) p_file and
// t_sim = time_offset + time_scale * (t_file - t_file_first): a pedestrian appears at its first
// sample, leaves after its last, and is interpolated linearly in between. Replayed pedestrians do
// not react to the car.
//
// Walk-in / walk-out (walk_in_s, walk_out_s > 0): a recording starts and ends its tracks at the edge
// of the area its camera saw, so a crowd placed on a route would make people materialise next to the
// car (and a looped clip restart them all at once). With a walk-in, a pedestrian walks the walk_in_s
// before its first sample in a straight line onto it, with its entry velocity (the displacement over
// its first second of samples); with a walk-out it keeps its exit velocity for walk_out_s after its
// last. A track that starts (ends) standing walks in (out) at kReplayWalkPace along its overall
// displacement, or radially from (to) the centre of the recording when it has none. In a looped clip
// each repetition walks in and out on its own, so two repetitions of one track can be present at
// once; repetition r of track i has the id id_base + i + (r mod slots) * tracks, slots being the most
// repetitions that can overlap. 0 and 0 = the recording as it is (appear / leave).
//
// Spawn clearance (spawn_clearance_m > 0): a pedestrian (a repetition of a track) whose first position
// in the world (the walk-in's start, or its first sample) is closer than this to the car's footprint
// is left out until that repetition ends: nobody materialises beside the car. 0 = off.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "drivers/sim/pedestrians.hpp"
#include "navigation/core/result.hpp"

namespace bisnav::sim {

struct TrackSample {
  double t = 0.0;  // s, file time
  Vec2 p = Vec2::Zero();
};

struct TrajectorySet {
  std::string source;                            // file path
  std::map<int, std::vector<TrackSample>> tracks;  // ped id -> samples, strictly increasing t
  double t_first = 0.0, t_last = 0.0;            // s
  std::size_t rows = 0;
};

Result<TrajectorySet> loadEthUcy(const std::string& path, double seconds_per_frame);
Result<TrajectorySet> loadVciCsv(const std::string& path, double fps);
// Same parsers on in-memory text (name used in messages).
Result<TrajectorySet> parseEthUcy(const std::string& text, const std::string& name, double seconds_per_frame);
Result<TrajectorySet> parseVciCsv(const std::string& text, const std::string& name, double fps);

// Speed of every consecutive sample pair (m/s), for checks.
std::vector<double> sampleSpeeds(const TrajectorySet& set);

struct ReplayPlacement {
  Vec2 offset = Vec2::Zero();  // m
  double rotation = 0.0;       // rad
  double time_offset = 0.0;    // s, sim time of the file's first sample
  double time_scale = 1.0;     // sim seconds per file second (> 0)
  double radius = 0.25;        // m
  bool loop = false;           // restart when the file ends
  double walk_in_s = 0.0;      // s (sim), walking onto the first sample; 0 = appear there
  double walk_out_s = 0.0;     // s (sim), walking on after the last sample; 0 = leave there
  double spawn_clearance_m = 0.0;  // m, no appearance this close to the car's footprint; 0 = off
};

// Pace (m/s, sim) of a walk-in or walk-out of a track that starts or ends standing.
inline constexpr double kReplayWalkPace = 1.0;

class ReplayCrowd final : public PedestrianSource {
 public:
  // id_base: ids in the simulation are id_base + index of the track (+ a repetition slot, above).
  ReplayCrowd(std::shared_ptr<const TrajectorySet> set, ReplayPlacement placement, int id_base);
  void step(double t, double dt, const World& world, const CarView& car, const std::vector<Pedestrian>& others) override;
  void appendActive(std::vector<Pedestrian>* out) const override;
  std::size_t trackCount() const { return tracks_.size(); }
  // Repetitions left out so far because they would have appeared within spawn_clearance_m of the car.
  std::size_t spawnsLeftOut() const override { return left_out_; }

 private:
  struct Track {
    int id;
    const std::vector<TrackSample>* samples;
    Vec2 v_in = Vec2::Zero(), v_out = Vec2::Zero();  // file frame, file m per file s
    int started = -1;               // the latest repetition that has appeared (or was left out)
    std::vector<int> left_out;      // repetitions left out by the spawn clearance (the recent ones)
  };
  // Position and velocity (file frame, file units) of a track at file time tf, if present then.
  bool stateAt(const Track& tr, double tf, Vec2* p, Vec2* v) const;
  std::shared_ptr<const TrajectorySet> set_;
  ReplayPlacement place_;
  std::vector<Track> tracks_;
  int slots_ = 1;  // repetitions of a looped clip that can be present at once
  std::size_t left_out_ = 0;
  std::vector<Pedestrian> active_;
};

}  // namespace bisnav::sim
