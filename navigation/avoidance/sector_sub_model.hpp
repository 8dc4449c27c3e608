#pragma once
// One sector of the Bayesian obstacle avoidance (paper §3; tech-notes §3, parametrisation [DESIGN]
// verified in verify/oa.py). Sector i covers an angular interval of the laser field; D_i is the
// smallest range seen in it. Its sub-model is a separable Gaussian over the applied command:
//
//   P_i(V, Phi | Vd, Phid, D_i) = N(V; muV_i, sigV_i) * N(Phi; muPhi_i, sigPhi_i)
//   muV_i   = Vd * sig(D_i; dV0 + dV1 c_i, wV)                      c_i = cos(alpha_i)
//   sigV_i  = sigV_min + (sigV_max - sigV_min) * sig(D_i; dSV0 + dSV1 c_i, wSV)
//   s_i     = sig(D_i; dP0 + dP1 c_i, wP)
//   muPhi_i = s_i Phid + (1 - s_i) Phi_away_i,  Phi_away_i = -sgn(alpha_i) Phi_max  (obstacle left -> steer right)
//   sigPhi_i = sigP_min + (sigP_max - sigP_min) * sig(D_i; dSP0 + dSP1 c_i, wSP)
//   Vd <= 0 (the front laser sees nothing behind): muV = Vd, sigV = sigV_max, muPhi = Phid, sigPhi = sigP_max.
// sig(d; d0, w) = 1 / (1 + exp(-(d - d0) / w)). Distances may be scaled with speed: every threshold
// d0 gets + max(Vd, 0) * reaction_time_s (0 by default = the verified table).
//
// Units: V in m/s (speed of F), Phi in rad (front steering), D in m, alpha in rad (laser frame,
// counter-clockwise positive, 0 = straight ahead). Pure value type, thread-compatible.

namespace bisnav {

struct SectorModelParams {
  double dV0 = 0.5, dV1 = 2.0, wV = 0.25;     // speed mean threshold (m), width (m)
  double dSV0 = 0.5, dSV1 = 2.5, wSV = 0.30;  // speed deviation threshold
  double dP0 = 1.0, dP1 = 2.0, wP = 0.30;     // steering mean blend threshold
  double dSP0 = 1.0, dSP1 = 2.5, wSP = 0.30;  // steering deviation threshold
  double sigV_min = 0.05, sigV_max = 1.5;     // m/s
  double sigP_min = 0.05, sigP_max = 0.8;     // rad
  double reaction_time_s = 0.0;               // s, thresholds grow by Vd * reaction_time_s
};

// The Gaussian of one sub-model for given inputs.
struct SectorGaussian {
  double mu_v = 0.0, sigma_v = 1.0;      // m/s
  double mu_phi = 0.0, sigma_phi = 1.0;  // rad
};

double sigmoid(double d, double d0, double w);

class SectorSubModel {
 public:
  SectorSubModel() = default;
  // alpha: sector centre angle (rad); phi_max: steering magnitude used for Phi_away.
  SectorSubModel(double alpha, double phi_max, const SectorModelParams& p);

  SectorGaussian evaluate(double v_desired, double phi_desired, double distance) const;
  double alpha() const { return alpha_; }

 private:
  double alpha_ = 0.0;
  double c_ = 1.0;
  double phi_away_ = 0.0;
  SectorModelParams p_;
};

}  // namespace bisnav
