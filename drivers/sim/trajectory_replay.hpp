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
};

class ReplayCrowd final : public PedestrianSource {
 public:
  // id_base: ids in the simulation are id_base + index of the track.
  ReplayCrowd(std::shared_ptr<const TrajectorySet> set, ReplayPlacement placement, int id_base);
  void step(double t, double dt, const World& world, const CarView& car, const std::vector<Pedestrian>& others) override;
  void appendActive(std::vector<Pedestrian>* out) const override;
  std::size_t trackCount() const { return tracks_.size(); }

 private:
  struct Track {
    int id;
    const std::vector<TrackSample>* samples;
    std::size_t cursor = 0;
  };
  std::shared_ptr<const TrajectorySet> set_;
  ReplayPlacement place_;
  std::vector<Track> tracks_;
  std::vector<Pedestrian> active_;
};

}  // namespace bisnav::sim
