#pragma once
// N-sector nearest-obstacle summary of a laser scan: the input D_1..N of the Bayesian obstacle
// avoidance (paper §3; tech-notes §3). Sector i (0-based) covers [fov_min + i w, fov_min + (i+1) w),
// w = (fov_max - fov_min) / N, angles in the VEHICLE frame orientation (beam angle + the laser's yaw on
// the body), counter-clockwise positive, 0 = straight ahead; distances are ranges from the laser origin.
// Beams outside the field, and "no return" beams, contribute nothing; an empty sector reads max_distance.
// Blinded sensor (issue 6, session 4): a finite return closer than self_range (or range_min) is the car
// itself when it is a stray beam, but something pressed against the laser window when it covers a
// sector: a sector where at least blind_fraction of the beams are such returns reads 0 m (blocked), so a
// pedestrian standing against the bumper is never taken for free space (students001 seed 2, t = 72.9 s:
// every beam read 0-0.02 m, the sectors read "free" and the car accelerated into the crowd).
// blind_fraction > 1 disables the rule.
// Allocation-free; the output is a fixed-capacity value.
#include <array>
#include <span>

#include "navigation/core/laser_scan.hpp"

namespace bisnav {

struct SectorOptions {
  int sectors = 8;
  double fov_min = -1.5707963267948966;  // rad
  double fov_max = 1.5707963267948966;   // rad
  double max_distance = 10.0;            // m, value of an empty sector ("free")
  double self_range = 0.10;              // m, returns closer than this are the car itself
  double blind_fraction = 0.5;           // of a sector's beams closer than self_range -> the sector reads 0
};

struct SectorDistances {
  static constexpr int kMaxSectors = 64;
  int count = 0;
  std::array<double, kMaxSectors> d{};  // m
  std::span<const double> view() const { return {d.data(), static_cast<std::size_t>(count)}; }
  // Sector index of an angle (vehicle-frame orientation), -1 outside the field.
  static int sectorOf(double angle, const SectorOptions& o);
};

// Fills `out` (count = options.sectors, clamped to kMaxSectors).
void computeSectorDistances(const LaserScan& scan, const SectorOptions& options, SectorDistances& out);

}  // namespace bisnav
