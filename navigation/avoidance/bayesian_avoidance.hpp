#pragma once
// Bayesian obstacle avoidance by command fusion (paper §3; tech-notes §3).
//
//   P(V, Phi | Vd, Phid, D_1..N) = sum_i P(S = i) P_i(V, Phi | Vd, Phid, D_i),   P(S = i) = 1/N   (mixture)
//   (V*, Phi*) = argmax over a regular grid V in [v_min, v_max] x Phi in [-phi_max, phi_max]
//
// The product alternative of Pradalier et al. (IROS'03, tech-notes §3 "product argmax") is available
// for comparison (FusionKind::kProduct). Sectors split the laser field [fov_min, fov_max] into N equal
// intervals; sector i (0-based) has centre fov_min + (i + 0.5) (fov_max - fov_min) / N. With the defaults
// (N = 8 over [-90°, 90°]) these are the note's sectors 1..8 (right to left).
//
// Cost: every component is separable, so the N Gaussians are tabulated once per call on the V axis and
// on the Phi axis (N (nV + nPhi) exponentials) and the mixture is a sum of N outer products: about
// nV nPhi N multiply-adds (201 x 161 x 8 = 0.26 M, ~0.1 ms). The product's argmax is separable exactly.
//
// Memory: every buffer is allocated in the constructor; fuse() and fusedGrid() never allocate.
// Thread-safety: fuse() mutates scratch buffers: one instance per thread.
#include <cstddef>
#include <span>
#include <vector>

#include "navigation/avoidance/sector_sub_model.hpp"

namespace bisnav {

enum class FusionKind { kMixture, kProduct };

struct AvoidanceOptions {
  int sectors = 8;
  double fov_min = -1.5707963267948966;  // rad, laser frame
  double fov_max = 1.5707963267948966;   // rad
  double v_min = -0.5;                   // m/s, grid lower bound
  double v_max = 2.0;                    // m/s, grid upper bound
  double phi_max = 0.40;                 // rad, grid +-bound and Phi_away magnitude
  int grid_v = 201;                      // cells on the V axis (step 0.0125 m/s with the defaults)
  int grid_phi = 161;                    // cells on the Phi axis (step 0.005 rad)
  int display_v = 26;                    // coarse grid for display (paper Fig. 8)
  int display_phi = 17;
  FusionKind fusion = FusionKind::kMixture;
  bool refine = false;                   // mixture: parabolic sub-cell refinement of the argmax (|shift| <= 1/2 cell)
  bool polish = false;                   // mixture: fixed-point ascent to the continuous mode within 1 cell of the
                                         // grid argmax (free space gives exactly (Vd, Phid)); the runner uses it
  SectorModelParams model;
};

struct AvoidanceResult {
  double v = 0.0;       // m/s, argmax V
  double phi = 0.0;     // rad, argmax Phi
  double density = 0.0; // value of the (mixture) density at the argmax; for kProduct the product
  int winner = -1;      // mixture: the sector whose component dominates at the argmax
};

// A coarse grid of the fused density for display: value(iv, ip) at V = v_min + iv dv, Phi = -phi_max + ip dphi,
// row-major by V (values[iv * phi_cells + ip]), normalised so that the maximum is 1.
struct DistributionGrid {
  int v_cells = 0, phi_cells = 0;
  double v_min = 0.0, v_max = 0.0, phi_min = 0.0, phi_max = 0.0;
  std::vector<float> values;
};

class BayesianAvoidance {
 public:
  static constexpr int kMaxSectors = 64;
  // Throws std::invalid_argument naming the bad option (start-up only).
  explicit BayesianAvoidance(const AvoidanceOptions& options = {});

  const AvoidanceOptions& options() const { return opt_; }
  int sectors() const { return opt_.sectors; }
  double sectorCentre(int i) const { return models_[static_cast<std::size_t>(i)].alpha(); }
  const SectorSubModel& subModel(int i) const { return models_[static_cast<std::size_t>(i)]; }

  // distances.size() must equal sectors(); non-finite or negative entries count as 0 (obstacle at contact).
  AvoidanceResult fuse(double v_desired, double phi_desired, std::span<const double> distances);
  // Fills `out` (allocated by makeDisplayGrid) from the inputs of the last fuse() call. No allocation.
  void fusedGrid(DistributionGrid& out) const;
  DistributionGrid makeDisplayGrid() const;

  // The density of the last fuse() at one point (tests, display).
  double density(double v, double phi) const;

 private:
  double gridV(int a) const { return opt_.v_min + (opt_.v_max - opt_.v_min) * a / (opt_.grid_v - 1); }
  double gridPhi(int b) const { return -opt_.phi_max + 2.0 * opt_.phi_max * b / (opt_.grid_phi - 1); }

  AvoidanceOptions opt_;
  std::vector<SectorSubModel> models_;
  std::vector<SectorGaussian> last_;   // per sector, from the last fuse()
  std::vector<double> gv_;             // sectors x grid_v: N(V_a; mu_v, sigma_v)
  std::vector<double> gp_;             // sectors x grid_phi
  std::vector<double> row_;            // grid_phi scratch
};

}  // namespace bisnav
