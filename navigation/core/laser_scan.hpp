#pragma once
// One planar laser sweep. Beam i has angle angle_min + i * angle_increment in the LASER frame
// (x forward, counter-clockwise positive); vehicle_from_laser places the laser on the body
// (frame of R, see vehicle_state.hpp). A range that is NaN, <= range_min or >= range_max is "no return".
// intensities is empty when the sensor gives none, else one value per beam in [0, 1]
// (retro-reflectors are bright, > 0.8; ordinary surfaces < 0.3).
#include <cmath>
#include <cstddef>
#include <vector>

#include "navigation/core/pose2.hpp"

namespace bisnav {

struct LaserScan {
  double stamp = 0.0;             // s, time of the first beam
  double scan_time = 0.0;         // s, duration of the sweep (0 = instantaneous)
  double angle_min = 0.0;         // rad
  double angle_increment = 0.0;   // rad
  float range_min = 0.05f;        // m
  float range_max = 50.0f;        // m
  std::vector<float> ranges;      // m
  std::vector<float> intensities; // empty or ranges.size()
  Pose2 vehicle_from_laser;

  std::size_t size() const { return ranges.size(); }
  double angle(std::size_t i) const { return angle_min + static_cast<double>(i) * angle_increment; }
  bool valid(std::size_t i) const {
    const float r = ranges[i];
    return std::isfinite(r) && r > range_min && r < range_max;
  }
  // The end point of beam i in the vehicle (R) frame. Only meaningful when valid(i).
  Vec2 pointInVehicle(std::size_t i) const {
    const double a = angle(i);
    return vehicle_from_laser * Vec2(ranges[i] * std::cos(a), ranges[i] * std::sin(a));
  }
};

}  // namespace bisnav
