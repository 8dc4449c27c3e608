#pragma once
// Reading a planned trajectory at an arbitrary nominal time (linear interpolation between the
// samples, clamped to [0, duration]). Pure functions, no allocation.
#include "navigation/core/trajectory.hpp"

namespace bisnav {

// The reference at nominal time t (s from the trajectory start). An empty trajectory gives a
// default sample. direction comes from the lower sample of the interval; at an exact sample, that sample.
TrajectorySample sampleAt(const Trajectory& trajectory, double t);

// Index of the sample whose flat output is nearest to p among samples with t in [t_lo, t_hi]
// (used to re-synchronise the nominal time). -1 for an empty trajectory.
int nearestSample(const Trajectory& trajectory, const Vec2& p, double t_lo, double t_hi);

}  // namespace bisnav
