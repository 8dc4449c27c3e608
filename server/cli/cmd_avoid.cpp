// bisnav avoid --sectors d1,...,dN --desired v,phi [--vehicle <yaml>] [--product] [--json]
// Inspection of the Bayesian obstacle avoidance (paper §3, tech-notes §3): the fused command and the
// coarse grid of the fused distribution (paper Fig. 8). Without --vehicle the grid is the tech-notes
// test range (V in [-0.5, 2.0], Phi in [-0.40, 0.40]); with it, [-v_reverse_max, v_max] x +-phi_max.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navigation/avoidance/bayesian_avoidance.hpp"
#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/runtime/vehicle_config.hpp"

namespace bisnav::cli {
namespace {

std::vector<double> parseList(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(parseNumber(item, what));
  return out;
}

}  // namespace

int cmdAvoid(int argc, char** argv) {
  try {
    Args args(argc, argv, {"json", "product", "refine"});
    args.allowOnly({"sectors", "desired", "vehicle", "json", "product", "refine"});
    const std::vector<double> d = parseList(args.str("sectors"), "--sectors");
    if (d.empty() || d.size() > static_cast<std::size_t>(BayesianAvoidance::kMaxSectors))
      throw UsageError("--sectors needs 1..64 comma-separated distances (m)");
    for (double x : d)
      if (!(x >= 0.0) || !std::isfinite(x)) throw UsageError("--sectors: distances must be finite and >= 0 m");
    const std::vector<double> des = parseList(args.str("desired"), "--desired");
    if (des.size() != 2) throw UsageError("--desired needs v,phi (m/s, rad)");
    AvoidanceOptions o;
    o.sectors = static_cast<int>(d.size());
    o.fusion = args.flag("product") ? FusionKind::kProduct : FusionKind::kMixture;
    o.refine = args.flag("refine");
    if (args.has("vehicle")) {
      auto p = loadVehicleFile(args.str("vehicle"));
      if (!p.ok()) {
        std::fprintf(stderr, "bisnav avoid: %s\n", p.error().toString().c_str());
        return 1;
      }
      o.v_min = -p->limits.v_reverse_max;
      o.v_max = p->limits.v_max;
      o.phi_max = p->limits.phi_max;
      o.grid_v = static_cast<int>(std::lround((o.v_max - o.v_min) / 0.0125)) + 1;
      o.grid_phi = static_cast<int>(std::lround(2.0 * o.phi_max / 0.005)) + 1;
    }
    // The desired command must lie in the grid the argmax searches (the vehicle's limits with --vehicle):
    // outside it the answer would be a clamped grid edge that no one asked for.
    if (!std::isfinite(des[0]) || des[0] < o.v_min - 1e-9 || des[0] > o.v_max + 1e-9) {
      std::ostringstream m;
      m << "--desired: v = " << des[0] << " m/s is outside [" << o.v_min << ", " << o.v_max << "] m/s";
      throw UsageError(m.str());
    }
    if (!std::isfinite(des[1]) || std::abs(des[1]) > o.phi_max + 1e-9) {
      std::ostringstream m;
      m << "--desired: phi = " << des[1] << " rad is outside +-" << o.phi_max << " rad";
      throw UsageError(m.str());
    }
    BayesianAvoidance oa(o);
    const AvoidanceResult r = oa.fuse(des[0], des[1], d);
    DistributionGrid g = oa.makeDisplayGrid();
    oa.fusedGrid(g);
    nlohmann::json j;
    j["v"] = r.v;
    j["phi"] = r.phi;
    j["fusion"] = o.fusion == FusionKind::kMixture ? "mixture" : "product";
    j["winner_sector"] = r.winner >= 0 ? r.winner + 1 : 0;  // 1-based as the note
    j["density"] = r.density;
    nlohmann::json subs = nlohmann::json::array();
    for (int i = 0; i < oa.sectors(); ++i) {
      const auto s = oa.subModel(i).evaluate(des[0], des[1], d[static_cast<std::size_t>(i)]);
      subs.push_back({{"sector", i + 1}, {"alpha_deg", oa.sectorCentre(i) * 180.0 / M_PI}, {"d", d[static_cast<std::size_t>(i)]},
                      {"mu_v", s.mu_v}, {"sigma_v", s.sigma_v}, {"mu_phi", s.mu_phi}, {"sigma_phi", s.sigma_phi}});
    }
    j["sub_models"] = subs;
    nlohmann::json grid;
    grid["v_min"] = g.v_min;
    grid["v_max"] = g.v_max;
    grid["phi_min"] = g.phi_min;
    grid["phi_max"] = g.phi_max;
    grid["v_cells"] = g.v_cells;
    grid["phi_cells"] = g.phi_cells;
    nlohmann::json rows = nlohmann::json::array();
    for (int a = 0; a < g.v_cells; ++a) {
      nlohmann::json row = nlohmann::json::array();
      for (int b = 0; b < g.phi_cells; ++b)
        row.push_back(std::round(g.values[static_cast<std::size_t>(a * g.phi_cells + b)] * 1e4) / 1e4);
      rows.push_back(row);
    }
    grid["values"] = rows;  // values[i_v][i_phi], normalised to max 1
    j["grid"] = grid;
    if (args.flag("json")) {
      std::cout << j.dump() << "\n";
    } else {
      std::printf("v = %.4f m/s, phi = %+.4f rad (%s, winner sector %d)\n", r.v, r.phi, j["fusion"].get<std::string>().c_str(),
                  j["winner_sector"].get<int>());
    }
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "bisnav avoid: %s\n", e.what());
    return 2;
  }
}

}  // namespace bisnav::cli
