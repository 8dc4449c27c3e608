#include "navigation/avoidance/sector_sub_model.hpp"

#include <algorithm>
#include <cmath>

namespace bisnav {

double sigmoid(double d, double d0, double w) { return 1.0 / (1.0 + std::exp(-(d - d0) / w)); }

SectorSubModel::SectorSubModel(double alpha, double phi_max, const SectorModelParams& p)
    : alpha_(alpha), c_(std::cos(alpha)), phi_away_(alpha > 0.0 ? -phi_max : (alpha < 0.0 ? phi_max : 0.0)), p_(p) {}

SectorGaussian SectorSubModel::evaluate(double vd, double phid, double d) const {
  SectorGaussian g;
  if (!(vd > 0.0)) {  // reverse or stopped: the front laser does not constrain the command
    g.mu_v = vd;
    g.sigma_v = p_.sigV_max;
    g.mu_phi = phid;
    g.sigma_phi = p_.sigP_max;
    return g;
  }
  const double extra = vd * p_.reaction_time_s;
  g.mu_v = vd * sigmoid(d, p_.dV0 + p_.dV1 * c_ + extra, p_.wV);
  g.sigma_v = p_.sigV_min + (p_.sigV_max - p_.sigV_min) * sigmoid(d, p_.dSV0 + p_.dSV1 * c_ + extra, p_.wSV);
  const double s = sigmoid(d, p_.dP0 + p_.dP1 * c_ + extra, p_.wP);
  g.mu_phi = s * phid + (1.0 - s) * phi_away_;
  g.sigma_phi = p_.sigP_min + (p_.sigP_max - p_.sigP_min) * sigmoid(d, p_.dSP0 + p_.dSP1 * c_ + extra, p_.wSP);
  return g;
}

}  // namespace bisnav
