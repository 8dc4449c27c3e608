#pragma once
// Vehicle files (config/vehicle/*.yaml) -> VehicleParams, validated. See config/vehicle/cycab.yaml
// for the format. Errors name file:line, the key and the allowed range.
#include <string>

#include "navigation/core/result.hpp"
#include "navigation/kinematics/vehicle_params.hpp"
#include "server/runtime/yaml_view.hpp"

namespace bisnav {

Result<VehicleParams> loadVehicleFile(const std::string& path);
// Parse the `vehicle:` block of an already loaded document (throws ConfigError).
VehicleParams parseVehicle(const YamlView& vehicle);

}  // namespace bisnav
