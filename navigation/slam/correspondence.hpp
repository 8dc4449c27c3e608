#pragma once
// Data association by correspondence-graph matching (tech-notes §5 step 2; paper §2.1).
//
// Nodes are candidate pairs (i, a): observation i <-> map landmark a. Two nodes (i,a), (j,b) with
// i != j and a != b are joined when the observed distance |z_i - z_j| agrees with the map distance
// |x_a - x_b| within tau = k_sigma * sqrt(sum of the four variances) + tau_floor. The maximum clique
// (Bron-Kerbosch with pivoting and size pruning, bitset adjacency, bounded node budget) is the
// largest mutually consistent assignment. Mirror solutions are rejected (every well-conditioned
// triangle of the clique must have the same orientation in the scan and the map), then a rigid fit
// removes any remaining point whose residual exceeds the gate.
//
// Two uses:
//  * tracking (a predicted pose is given): candidates are restricted to map landmarks inside a
//    Mahalanobis gate of the predicted position; a clique smaller than min_clique is accepted only
//    for mutually unique candidates (no other candidate for either side);
//  * global (no pose, relocalisation): every pair is a candidate; cliques < min_clique are refused.
// Pure, thread-safe.
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "navigation/core/pose2.hpp"
#include "navigation/slam/landmark_types.hpp"

namespace bisnav {

struct AssociationOptions {
  double k_sigma = 3.0;         // consistency test in sigmas
  double tau_floor = 0.02;      // m, added to the pairwise tolerance
  double gate_chi2 = 13.8;      // Mahalanobis^2 gate (2 dof, 99.9 %) for tracking candidates
  double gate_floor_m = 0.05;   // m, minimum gate radius
  int min_clique = 3;           // cliques below this are refused in global mode
  double min_triangle_area = 0.05;  // m^2, triangles used for the mirror test
  std::size_t node_budget = 200000;  // Bron-Kerbosch calls before returning the best so far
};

struct AssociationResult {
  std::vector<std::pair<int, int>> pairs;  // (observation index, map landmark index in the given list)
  bool mirror_rejected = false;
  bool budget_exhausted = false;
  std::size_t nodes = 0;                   // candidate nodes in the graph
};

// Maximum clique of an undirected graph given as adjacency lists (symmetric). Exposed for tests.
std::vector<int> maximumClique(const std::vector<std::vector<int>>& adjacency, std::size_t node_budget,
                               bool* budget_exhausted = nullptr);

// z: observations (vehicle frame). map: the landmarks to match against (map frame).
// predicted/predicted_cov: the predicted vehicle pose (tracking), or nullopt (global).
AssociationResult associate(const std::vector<LandmarkObservation>& z, const std::vector<MapLandmark>& map,
                            const std::optional<Pose2>& predicted, const Eigen::Matrix3d& predicted_cov,
                            const AssociationOptions& opt);

// Global relocalisation on a known map: associate() without a pose, then a rigid fit on the
// clique. Quality = (matched / observed) * exp(-rms^2 / (2 * sigma_ref^2)) with sigma_ref the RMS
// of the expected residual; 0 when fewer than min_clique landmarks match. `ambiguous` when a
// second, disjoint clique of the same size places the car elsewhere (> 0.5 m or > 0.1 rad).
std::optional<Relocalisation> relocalise(const std::vector<LandmarkObservation>& z,
                                         const std::vector<MapLandmark>& map, const AssociationOptions& opt);

// Tracking quality of one update: fraction of the observations that matched, times the residual
// factor above; 0 with no match.
double localisationQuality(int observed, int matched, double rms_m, double sigma_ref_m);

}  // namespace bisnav
