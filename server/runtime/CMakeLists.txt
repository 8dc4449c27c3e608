# Configuration loaders (YAML -> typed, validated structs).
add_library(bisnav_config STATIC yaml_view.cpp vehicle_config.cpp)
target_link_libraries(bisnav_config PUBLIC bisnav_kinematics yaml-cpp PRIVATE bisnav_warnings)
