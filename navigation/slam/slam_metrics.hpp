#pragma once
// Evaluation of SLAM output against ground truth (used by `bisnav slam replay` and the mapping
// driver). ATE after the optimal 2-D rigid alignment (Umeyama/Procrustes without scale).
#include <vector>

#include "navigation/core/pose2.hpp"

namespace bisnav {

struct TrajectoryError {
  Pose2 truth_from_estimate;  // the aligning transform
  double rms_m = 0.0, max_m = 0.0;
  double heading_rms_rad = 0.0, heading_max_rad = 0.0;
  std::size_t n = 0;
};

// estimate[i] and truth[i] are the same instants. align = false compares in the given frames.
TrajectoryError trajectoryError(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth, bool align = true);

// RMS distance between matched point sets after the optimal rigid alignment (or none).
double alignedRms(const std::vector<Vec2>& estimate, const std::vector<Vec2>& truth, bool align = true);

struct AssociationScore {
  std::size_t true_pos = 0, false_pos = 0, false_neg = 0;
  double precision() const { return true_pos + false_pos ? double(true_pos) / double(true_pos + false_pos) : 1.0; }
  double recall() const { return true_pos + false_neg ? double(true_pos) / double(true_pos + false_neg) : 1.0; }
};

// Scores associations online: call add() for each observation with its true identity and the map
// landmark id the filter assigned (-1 = none). A map landmark's identity is the true identity of its
// first observation; an association is correct when it agrees, a miss when a known landmark was
// seen but not associated.
class AssociationScorer {
 public:
  void add(int true_id, int assigned_id, bool was_new);
  const AssociationScore& score() const { return s_; }
  int trueIdOf(int map_id) const;

 private:
  std::vector<std::pair<int, int>> map_to_true_;
  std::vector<int> true_seen_;
  AssociationScore s_;
};

}  // namespace bisnav
