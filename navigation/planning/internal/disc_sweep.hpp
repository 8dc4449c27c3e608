#pragma once
// Private to bisnav_planning: certified footprint sweep with one free-motion budget per disc of
// the FootprintChecker's disc cover (issue 5 deliverable 3: checks at <= 5 cm along the path).
//
// The sweep of local_planner.hpp re-checks the whole footprint after (c - margin) / sqrt2 of the
// motion of its fastest point, c = the footprint's clearance. Here every disc i keeps its own value
// v_i = dist(centre_i) - disc radius from its last evaluation and its own travelled distance m_i
// since then; it is re-evaluated only when m_i reaches max(kSweepMinStep, (v_i - margin) / sqrt2)
// (the bilinear distance field is sqrt2-Lipschitz, so until then v_i - sqrt2 m_i >= margin holds).
// Near an obstacle only the few discs facing it are looked up at each check; the others keep their
// budget. Motion of disc i over a piece of path: <= a + r_i b with a = ds + shift_per_kappa |dkappa|
// (H's motion plus its shift in the body frame) and b = ds max|kappa| (rotation), r_i = the disc's
// distance from H at phi = 0 plus H's largest body-frame offset over the steering range.
// Same guarantee as LocalPlanner's sweep (every pose between checks clears the margin, or checks
// at most kSweepMinStep apart for each disc), fewer look-ups. Not thread-safe (mutable state);
// one per search.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "navigation/planning/internal/local_planner.hpp"

namespace bisnav::planning_internal {

class DiscSweep {
 public:
  // min_step: the floor of the free motion between two evaluations of a disc (kSweepMinStep for
  // the search and the connections; coarser for a mere filter).
  DiscSweep(const LocalPlanner& lp, double margin, double min_step = kSweepMinStep);

  // Evaluates every disc at q; false when the footprint is below the margin there.
  bool reset(const FlatConfig& q);
  // Copies the per-disc state of `other` (same planner and margin), without allocating.
  void copyState(const DiscSweep& other);
  // Moves along a piece of path whose poses are config_at(f), f in [0, 1] (f = 0: the current
  // point), with the motion of disc i over the whole piece <= a + r_i * b. Evaluates the discs whose
  // budget runs out where it runs out; false on a collision. The state ends at f = 1.
  template <class ConfigAt>
  bool advance(double a, double b, ConfigAt&& config_at);
  // Re-evaluates at q (the current point) the discs whose certified value fell below the margin
  // (those on the kSweepMinStep floor); after it lowerBound() >= margin. False on a collision.
  bool settle(const FlatConfig& q);
  // True when an obstacle lies surely inside the footprint at q (one of a few discs inscribed along
  // the car's long axis sees it, with 2 cells of slack): a cheap reject test for filters. Such a
  // pose cannot be reached by a collision-free sweep from a free pose.
  bool surelyInside(const FlatConfig& q) const;
  // Certified lower bound of the footprint clearance at the current point: min_i v_i - sqrt2 m_i.
  double lowerBound();
  long lookups() const { return lookups_; }
  long poses() const { return poses_; }
  long slow() const { return slow_; }

 private:
  bool evaluate(const FlatConfig& q, double threshold);  // discs with budget left <= threshold
  // Free motion left to disc i before its next evaluation.
  double left(std::size_t i) const { return budget_[i] - moved_[i]; }
  // Records the value v of disc i at the current point.
  void set(std::size_t i, double v) {
    val_[i] = v;
    budget_[i] = std::max(min_step_, (v - margin_) / kFieldLipschitz);
    moved_[i] = 0.0;
  }
  // Applies the motion of the fast path to every disc.
  void flush() {
    if (pend_a_ == 0.0 && pend_b_ == 0.0) return;
    for (std::size_t i = 0; i < moved_.size(); ++i) moved_[i] += pend_a_ + r_[i] * pend_b_;
    pend_a_ = pend_b_ = 0.0;
  }

  const LocalPlanner& lp_;
  const DistanceField& field_;
  double margin_, min_step_, disc_r_;
  std::vector<double> bx_, by_, r_;  // disc centres (body frame, R origin), rotation radii
  std::vector<double> val_, moved_;  // value at the last evaluation, motion since
  std::vector<double> budget_;       // free motion after the last evaluation
  std::vector<double> rate_, t_, e_;  // scratch of advance()
  std::vector<Vec2> in_c_;            // inscribed discs: centres (body frame), radii less slack
  std::vector<double> in_r_;
  std::vector<int> cand_;
  double r_max_ = 0.0;
  double pend_a_ = 0.0, pend_b_ = 0.0;  // motion not yet applied to moved_ (fast path)
  double min_left_ = -1.0;              // min_i left(i) when pend = 0 (valid after advance)
  long lookups_ = 0, poses_ = 0, slow_ = 0;
};

template <class ConfigAt>
bool DiscSweep::advance(double a, double b, ConfigAt&& config_at) {
  // Fast path: no disc can run out within this piece (every disc moves <= a + r_max b).
  if (pend_a_ + a + r_max_ * (pend_b_ + b) <= min_left_) {
    pend_a_ += a;
    pend_b_ += b;
    return true;
  }
  flush();
  ++slow_;
  const std::size_t n = val_.size();
  // Candidates: the discs whose budget runs out within this piece; t_[i]: the fraction of the
  // piece where it does; e_[i]: where disc i was last evaluated (0: before the piece).
  cand_.clear();
  double next = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    rate_[i] = a + r_[i] * b;
    e_[i] = 0.0;
    const double l = left(i);
    if (!(rate_[i] > 0.0) || l >= rate_[i]) continue;  // not due within this piece
    t_[i] = l / rate_[i];
    cand_.push_back(static_cast<int>(i));
    next = std::min(next, t_[i]);
  }
  while (next < 1.0) {
    const double f = std::max(0.0, next);
    // Evaluate the discs that ran out, and those within min_step of it (one pose for several).
    ++poses_;
    const Pose2 pose = lp_.poseOf(config_at(f));
    const double co = std::cos(pose.theta), si = std::sin(pose.theta);
    next = 1.0;
    std::size_t keep = 0;
    for (std::size_t c = 0; c < cand_.size(); ++c) {
      const auto i = static_cast<std::size_t>(cand_[c]);
      if ((t_[i] - f) * rate_[i] <= min_step_) {
        ++lookups_;
        const double v = field_.at(Vec2(pose.x + co * bx_[i] - si * by_[i], pose.y + si * bx_[i] + co * by_[i])) - disc_r_;
        if (!(v >= margin_)) {
          min_left_ = -1.0;  // state abandoned: the caller resets
          return false;
        }
        set(i, v);
        e_[i] = f;
        t_[i] = f + budget_[i] / rate_[i];
        if (t_[i] >= 1.0) continue;  // not due again within this piece
      }
      cand_[keep++] = static_cast<int>(i);
      next = std::min(next, t_[i]);
    }
    cand_.resize(keep);
  }
  min_left_ = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    moved_[i] += (1.0 - e_[i]) * rate_[i];
    min_left_ = std::min(min_left_, left(i));
  }
  return true;
}

}  // namespace bisnav::planning_internal
