# The `bisnav` command-line tool: one executable, one source file per sub-command.
add_executable(bisnav
  main.cpp
  args.cpp
  cmd_kinematics.cpp
  cmd_avoid.cpp
  cmd_sim.cpp
  cmd_plan.cpp
  cmd_slam.cpp
)
target_link_libraries(bisnav PRIVATE bisnav_kinematics bisnav_config nlohmann_json::nlohmann_json bisnav_warnings)
install(TARGETS bisnav RUNTIME DESTINATION bin)
target_link_libraries(bisnav PRIVATE bisnav_scenario)
target_link_libraries(bisnav PRIVATE bisnav_planning bisnav_grid_io bisnav_distance_field)
target_link_libraries(bisnav PRIVATE bisnav_maps bisnav_mapping_driver)
target_link_libraries(bisnav PRIVATE bisnav_avoidance)
target_link_libraries(bisnav PRIVATE bisnav_autonomous_driver)
