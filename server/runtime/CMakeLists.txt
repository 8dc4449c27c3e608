# Configuration loaders (YAML -> typed, validated structs).
add_library(bisnav_config STATIC yaml_view.cpp vehicle_config.cpp)
target_link_libraries(bisnav_config PUBLIC bisnav_kinematics yaml-cpp PRIVATE bisnav_warnings)
# Simulator configuration (issue 3): world and scenario files -> typed structs.
add_library(bisnav_simconfig STATIC world_config.cpp scenario_config.cpp)
target_link_libraries(bisnav_simconfig PUBLIC bisnav_config bisnav_sim PRIVATE bisnav_warnings)
# Headless scenario runner + the ScenarioDriver plug-ins built in here (manual).
add_library(bisnav_scenario STATIC scenario_runner.cpp manual_driver.cpp)
target_link_libraries(bisnav_scenario PUBLIC bisnav_simconfig bisnav_sim nlohmann_json::nlohmann_json PRIVATE bisnav_warnings)
# Grid map files (issue 5, planner engineer): ROS map_server PGM+YAML, Moving AI .map, TPCAP cases.
add_library(bisnav_grid_io STATIC grid_io.cpp)
target_link_libraries(bisnav_grid_io PUBLIC bisnav_config PRIVATE opencv_core opencv_imgproc opencv_imgcodecs bisnav_warnings)
