#pragma once
// World files (config/worlds/*.yaml) -> sim::WorldSpec, validated (file:line, key, range).
//
//   world:
//     name: carpark
//     cell_size: 2.0                      # m, spatial index cell
//     polygons:                           # closed polygons, map frame, m
//       - {kind: building, name: hall, points: [[x, y], ...], reflectivity: 0.25}
//     rectangles:                         # oriented boxes
//       - {kind: kerb, centre: [x, y], size: [length, width], heading_deg: 0}
//     car_rows:                           # parked cars: slot k centre = start + k * pitch * (cos d, sin d)
//       - {start: [x, y], direction_deg: 0, count: 13, pitch: 2.6, car_size: [4.4, 1.8],
//          car_heading_deg: 90, skip: [3, 8]}      # skip = empty slots (0-based)
//     cylinders:
//       - {kind: tree, centre: [x, y], radius: 0.35}
//     reflectors:                         # retro-reflective beacons on poles (kind reflector)
//       - {centre: [x, y], radius: 0.05, name: R01}
// kind is one of building, wall, kerb, car, pole, tree, other. Default reflectivity: reflectors
// 0.95, buildings/walls 0.25, cars 0.2, kerbs 0.15, trees 0.1, poles 0.2.
#include <string>

#include "drivers/sim/world.hpp"
#include "navigation/core/result.hpp"
#include "server/runtime/yaml_view.hpp"

namespace bisnav {

Result<sim::WorldSpec> loadWorldFile(const std::string& path);
sim::WorldSpec parseWorld(const YamlView& world);  // the `world:` block; throws ConfigError

}  // namespace bisnav
