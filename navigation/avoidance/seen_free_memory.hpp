#pragma once
// Seen-free memory for reversing (issue 6, session 5; a design addition beyond the paper). The only
// laser looks forward, so nothing behind the car is observed while it reverses: most at-fault contacts
// left after the pedestrian governor were the rear bumper reversing at 0.2-0.65 m/s into pedestrians
// who had never been tracked (students001 seed 17: 7 of 8). This memory records, per cell of a
// car-centred map-frame grid, the last time a laser beam passed through it without a return (up to
// hit_margin before the beam's end point, at most max_range). rearSeenFreeDepth() is the depth behind
// the rear bumper (the car's width + lateral_margin) over which every cell was seen free within
// max_age_s: the reverse speed is then capped so the car stops inside that depth (BlindZoneGuard::
// limitReverse). A pedestrian can still walk into that space from unseen space faster than max_age_s
// allows for; the bound is only as good as max_age_s is short against a pedestrian's walk.
// Memory: the grid is allocated at construction; the grid re-centres on the car (forgetting everything,
// no allocation) when the car comes within recentre_m of its border. Not thread-safe (control loop).
#include <vector>

#include "navigation/core/laser_scan.hpp"
#include "navigation/core/pose2.hpp"

namespace bisnav {

struct SeenFreeOptions {
  bool enabled = true;
  double resolution = 0.25;     // m per cell
  double half_extent = 20.0;    // m, the grid spans the car's position +- this
  double recentre_m = 8.0;      // m, re-centre when the car is this close to the border
  double max_range = 8.0;       // m, beams mark free space up to this range
  double hit_margin = 0.3;      // m, not marked before a return (the obstacle's own cells)
  double max_age_s = 2.0;       // s, a cell counts as free when seen free at most this long ago
  double lateral_margin = 0.2;  // m, beyond the car's half width
  double max_depth = 4.0;       // m, how far back the query looks
  double out_of_view_s = 0.5;   // s, a remembered pedestrian not seen for longer is "out of view" (3-4 scans)
  double people_radius = 10.0;  // m, the runner applies the cap only while the blind-zone guard remembers a
                                // pedestrian this near (seen within its memory_s): where nobody was seen,
                                // reversing is not gated (a parking manoeuvre at the goal needs it)
};

class SeenFreeMemory {
 public:
  explicit SeenFreeMemory(const SeenFreeOptions& options = {});
  // After each scan (stamp = scan.stamp).
  void observe(const LaserScan& scan, const Pose2& map_from_vehicle, const Pose2& vehicle_from_laser);
  // Depth (m) behind the rear bumper seen free within max_age_s; max_depth when all of it; 1e9 when disabled.
  double rearSeenFreeDepth(const Pose2& map_from_vehicle, double rear_x, double half_width, double now) const;
  const SeenFreeOptions& options() const { return opt_; }

 private:
  bool cell(const Vec2& p, int* c, int* r) const;
  void recentre(const Vec2& centre);
  SeenFreeOptions opt_;
  int n_ = 0;                     // cells per side
  Vec2 origin_ = Vec2::Zero();    // map-frame corner of cell (0, 0)
  bool anchored_ = false;
  std::vector<float> seen_;       // last seen-free time, -1e30 = never
};

}  // namespace bisnav
