#pragma once
// Types shared by the landmark SLAM filters (issue 4 §2, tech-notes §5).
// Frames: observations in the VEHICLE frame (R, x forward); map landmarks in the MAP frame.
// Units: m, rad; covariances in m^2.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "navigation/core/pose2.hpp"

namespace bisnav {

// One landmark seen in one scan.
struct LandmarkObservation {
  Vec2 p = Vec2::Zero();                                          // m, vehicle frame
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 9e-4;       // m^2
  int id = -1;  // identity given by the source (log ids, simulator), -1 = unknown. Used only when
                // SlamOptions::use_ids is set; otherwise kept for evaluation.
};

struct MapLandmark {
  int id = 0;
  Vec2 p = Vec2::Zero();                                          // m, map frame
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 1e-4;       // m^2
  int observations = 0;                                           // times associated
};

struct LandmarkMap {
  std::vector<MapLandmark> landmarks;
  const MapLandmark* find(int id) const {
    for (const auto& l : landmarks)
      if (l.id == id) return &l;
    return nullptr;
  }
};

enum class SlamMode {
  kMapping,       // add new landmarks, refine the map
  kLocalisation,  // map frozen: association + pose only
};

enum class SlamFilterType { kGpf, kEkf };

// The result of one update (one scan).
struct SlamUpdateInfo {
  int observed = 0;
  int matched = 0;            // observations associated with existing landmarks
  int added = 0;              // new (tentative) landmarks
  int pruned = 0;             // spurious tentative landmarks removed this update
  std::vector<int> assigned;  // per observation: map landmark id, or -1 (unassociated / rejected)
  double quality = 0.0;       // [0, 1], see localisationQuality() in correspondence.hpp
};

// Outcome of a global relocalisation (unknown pose, known map).
struct Relocalisation {
  Pose2 map_from_vehicle;
  int matched = 0;
  double rms_m = 0.0;     // residual of the matched landmarks after the fit
  double quality = 0.0;   // [0, 1]
  bool ambiguous = false; // another, different clique of the same size was found
};

}  // namespace bisnav
