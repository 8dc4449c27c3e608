#pragma once
// Synthetic landmark world and drive for the SLAM tests: random landmarks, a smooth path,
// Gaussian observation noise, noisy odometry increments. Deterministic for a seed.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "navigation/slam/landmark_types.hpp"

namespace bisnav::test {

struct SyntheticStep {
  Pose2 truth;
  Pose2 odom_delta;  // noisy increment from the previous step
  std::vector<LandmarkObservation> obs;  // id = true landmark index
};

inline std::vector<Vec2> randomLandmarks(int n, double w, double h, unsigned seed, double min_sep = 1.5) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(-w / 2, w / 2), uy(-h / 2, h / 2);
  std::vector<Vec2> out;
  while (static_cast<int>(out.size()) < n) {
    const Vec2 p(ux(rng), uy(rng));
    bool ok = true;
    for (const auto& q : out) ok = ok && (p - q).norm() > min_sep;
    if (ok) out.push_back(p);
  }
  return out;
}

// Landmarks within `range` in front of the step's true pose (180 degree field of view), with
// Gaussian noise; id = the true landmark index.
inline void observeLandmarks(SyntheticStep& s, const std::vector<Vec2>& lms, double range, double sigma,
                             std::mt19937& rng, std::normal_distribution<double>& n01) {
  const Pose2 inv = s.truth.inverse();
  for (std::size_t q = 0; q < lms.size(); ++q) {
    const Vec2 v = inv * lms[q];
    if (v.norm() > range || v.x() < 0) continue;
    LandmarkObservation o;
    o.p = v + Vec2(sigma * n01(rng), sigma * n01(rng));
    o.cov = Eigen::Matrix2d::Identity() * sigma * sigma;
    o.id = static_cast<int>(q);
    s.obs.push_back(o);
  }
}

// A loop around an ellipse of radii (a, b), `steps` steps, observing landmarks within `range`
// in front (180 degree field of view).
inline std::vector<SyntheticStep> ellipseDrive(const std::vector<Vec2>& lms, double a, double b, int steps,
                                               double range, double sigma, double odom_sigma, unsigned seed,
                                               bool shuffle = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<SyntheticStep> out;
  Pose2 prev;
  for (int k = 0; k < steps; ++k) {
    const double t = 2.0 * kPi * k / steps;
    const double x = a * std::cos(t), y = b * std::sin(t);
    const double th = std::atan2(b * std::cos(t), -a * std::sin(t));
    SyntheticStep s;
    s.truth = {x, y, th};
    if (k > 0) {
      Pose2 d = prev.inverse() * s.truth;
      const double dist = std::hypot(d.x, d.y);
      d.x += odom_sigma * dist * n01(rng);
      d.y += odom_sigma * dist * n01(rng);
      d.theta += 0.5 * odom_sigma * dist * n01(rng);
      s.odom_delta = d;
    }
    observeLandmarks(s, lms, range, sigma, rng, n01);
    if (shuffle) std::shuffle(s.obs.begin(), s.obs.end(), rng);
    prev = s.truth;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace bisnav::test

namespace bisnav::test {

// A rectangular loop (w x h, corners rounded with radius r) driven `laps` times at `step` m per
// scan, with landmarks only where the caller put them (e.g. a few near each corner: long stretches
// with 0-2 in view). The odometry has a systematic yaw-rate scale error `yaw_scale` (turns are
// over- or under-estimated, as with a steering calibration error) plus noise; the SLAM is given
// OdometryNoise{} by the caller, so the heading error after a corner is several sigmas.
inline std::vector<SyntheticStep> rectangleDrive(const std::vector<Vec2>& lms, double w, double h, double r, int laps,
                                                 double step, double range, double sigma, double yaw_scale,
                                                 unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  // Path as a sequence of poses: straight sides and quarter circles, counter-clockwise from (r, 0).
  std::vector<Pose2> path;
  const double side[4] = {w - 2 * r, h - 2 * r, w - 2 * r, h - 2 * r};
  Pose2 p{r, 0, 0};
  for (int lap = 0; lap < laps; ++lap)
    for (int s = 0; s < 4; ++s) {
      for (double d = 0; d < side[s]; d += step) {
        path.push_back(p);
        p = p * Pose2{step, 0, 0};
      }
      const double arc = 0.5 * kPi * r;
      for (double d = 0; d < arc; d += step) {
        path.push_back(p);
        const double dth = step / r;
        p = p * Pose2{r * std::sin(dth), r * (1 - std::cos(dth)), dth};
      }
    }
  std::vector<SyntheticStep> out;
  for (std::size_t k = 0; k < path.size(); ++k) {
    SyntheticStep s;
    s.truth = path[k];
    if (k > 0) {
      Pose2 d = path[k - 1].inverse() * path[k];
      const double dist = std::hypot(d.x, d.y);
      d.x += 0.01 * dist * n01(rng);
      d.y += 0.01 * dist * n01(rng);
      d.theta = d.theta * (1.0 + yaw_scale) + 0.002 * dist * n01(rng);
      s.odom_delta = d;
    }
    observeLandmarks(s, lms, range, sigma, rng, n01);
    std::shuffle(s.obs.begin(), s.obs.end(), rng);
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace bisnav::test
