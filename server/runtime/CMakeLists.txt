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
# Execution pipeline (issue 6): localisation -> perception -> selector -> law -> avoidance -> limiter.
add_library(bisnav_mission_runner STATIC mission_runner.cpp crowd_detour.cpp)
target_link_libraries(bisnav_mission_runner PUBLIC bisnav_control bisnav_avoidance bisnav_perception bisnav_kinematics PRIVATE bisnav_warnings)
# Map building (issue 4): map files + map directory, landmark log v1 + replay, odometry history, mapping driver.
add_library(bisnav_maps STATIC map_store.cpp landmark_log.cpp odometry_history.cpp)
target_link_libraries(bisnav_maps PUBLIC bisnav_slam bisnav_mapping nlohmann_json::nlohmann_json
  PRIVATE bisnav_grid_io PkgConfig::SODIUM bisnav_warnings)
# bisnavd (issue 7): server config, composition root (threads, sim backend, ApiBackend), executable.
add_library(bisnav_server_config STATIC server_config.cpp)
target_link_libraries(bisnav_server_config PUBLIC bisnav_config PRIVATE bisnav_warnings)
# Thread priorities and the priority-inheriting mutex (control thread vs workers).
add_library(bisnav_threads STATIC thread_priority.cpp)
target_link_libraries(bisnav_threads PUBLIC bisnav_core Threads::Threads PRIVATE bisnav_warnings)
# Replanning (issue 6 §5): the current obstacle map and the replan policy, one implementation for
# bisnavd and the scenario runner's autonomous driver.
add_library(bisnav_replan STATIC replan_obstacles.cpp replan_planner.cpp)
target_link_libraries(bisnav_replan PUBLIC bisnav_planning bisnav_threads PRIVATE bisnav_distance_field bisnav_mission_runner bisnav_warnings)
add_library(bisnav_app STATIC app.cpp app_backend.cpp app_control.cpp app_planner.cpp control_backend.cpp slam_worker.cpp)
target_link_libraries(bisnav_app
  PUBLIC bisnav_server_config bisnav_threads bisnav_replan
  PRIVATE bisnav_http bisnav_ws bisnav_mission bisnav_simconfig bisnav_sim bisnav_maps bisnav_mapping
          bisnav_distance_field bisnav_planning bisnav_mission_runner bisnav_slam bisnav_perception bisnav_can bisnav_laser
          spdlog::spdlog bisnav_warnings)
add_executable(bisnavd bisnavd_main.cpp)
target_link_libraries(bisnavd PRIVATE bisnav_app bisnav_server_config spdlog::spdlog bisnav_warnings)
install(TARGETS bisnavd RUNTIME DESTINATION bin)
add_library(bisnav_mapping_driver STATIC mapping_driver.cpp)
target_link_libraries(bisnav_mapping_driver PUBLIC bisnav_maps bisnav_scenario bisnav_perception PRIVATE bisnav_warnings)
# Execution in simulation (issue 6): the "autonomous" scenario driver, SLAM localiser adapter, metrics.
add_library(bisnav_autonomous_driver STATIC autonomous_driver.cpp slam_localiser.cpp exec_metrics.cpp)
target_link_libraries(bisnav_autonomous_driver PUBLIC bisnav_mission_runner bisnav_scenario bisnav_maps
  PRIVATE bisnav_planning bisnav_replan bisnav_distance_field bisnav_slam bisnav_perception bisnav_warnings)
