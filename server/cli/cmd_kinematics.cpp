// bisnav kinematics flat --L <m> --k <k> --phi <rad> [--phi-max <rad>] --json
// bisnav kinematics flat --vehicle <yaml> --phi <rad> --json
// Prints the flat-output geometry in the body frame of tech-notes §2.1 (R at the origin, F at (L, 0)).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "navigation/kinematics/vehicle_model.hpp"
#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/runtime/vehicle_config.hpp"

namespace bisnav::cli {
namespace {

int usageError(const std::string& msg) {
  std::fprintf(stderr, "bisnav kinematics: %s\n", msg.c_str());
  return 2;
}

int flat(int argc, char** argv) {
  Args args(argc, argv, {"json"});
  args.allowOnly({"L", "k", "phi", "phi-max", "vehicle", "json"});
  VehicleParams params = cycabDefaults();
  if (args.has("vehicle")) {
    if (args.has("L") || args.has("k")) throw UsageError("give either --vehicle or --L/--k, not both");
    auto loaded = loadVehicleFile(args.str("vehicle"));
    if (!loaded) throw UsageError(loaded.error().message);
    params = *loaded;
  } else {
    if (!args.has("L")) throw UsageError("missing --L (or --vehicle)");
    if (!args.has("k")) throw UsageError("missing --k (or --vehicle)");
    params.wheelbase = args.num("L");
    params.coupling.kind = SteeringCoupling::Kind::kLinear;
    params.coupling.k = args.num("k");
    if (!(params.coupling.k >= -1.0 && params.coupling.k < 1.0)) {
      throw UsageError("--k " + args.str("k") + " is out of range [-1, 1)");
    }
    if (!(params.wheelbase > 0.0)) throw UsageError("--L must be > 0");
    params.footprint = VehicleParams::rectangle(params.wheelbase, 0.35, 0.35, 1.2);
    // Without a vehicle file the steering limit is the geometric one unless given.
    params.limits.phi_max = args.num("phi-max", 1.0);
  }
  const double phi = args.num("phi");
  auto model = VehicleModel::create(params);
  if (!model) throw UsageError(model.error().message);
  const double phi_max = (*model)->params().limits.phi_max;
  if (std::fabs(phi) > phi_max) {
    throw UsageError("|--phi| = " + std::to_string(std::fabs(phi)) + " exceeds phi_max = " + std::to_string(phi_max));
  }
  const FlatGeometry g = (*model)->flat(phi);
  const Vec2 c = (*model)->icr(phi);
  nlohmann::json out;
  out["L"] = params.wheelbase;
  out["phi"] = phi;
  out["phi_rear"] = (*model)->rearSteer(phi);
  out["P"] = g.P;
  out["Q"] = g.Q;
  out["gamma"] = g.gamma;
  out["kappa"] = g.kappa;
  out["dkappa_dphi"] = g.dkappa;
  out["H"] = {params.wheelbase + g.P, g.Q};
  if (std::isfinite(c.x()) && std::isfinite(c.y())) {
    out["icr"] = {c.x(), c.y()};
  } else {
    out["icr"] = nullptr;  // straight driving: the ICR is at infinity
  }
  out["icr_asymptote_x"] = (*model)->icrAsymptoteX();
  if (args.flag("json")) {
    std::cout << out.dump() << "\n";
  } else {
    std::cout << out.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

int cmdKinematics(int argc, char** argv) {
  if (argc < 2) return usageError("usage: bisnav kinematics flat (--L <m> --k <k> | --vehicle <yaml>) --phi <rad> [--json]");
  const std::string sub = argv[1];
  try {
    if (sub == "flat") return flat(argc - 1, argv + 1);
  } catch (const UsageError& e) {
    return usageError(e.what());
  }
  return usageError("unknown sub-command '" + sub + "' (expected: flat)");
}

}  // namespace bisnav::cli
