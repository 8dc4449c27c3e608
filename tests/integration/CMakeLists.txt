# integration tests
bisnav_add_test(sim_determinism_test SOURCES sim_determinism_test.cpp LIBS bisnav_scenario LABEL integration)
# bisnavd over loopback (server engineer): starts build/bin/bisnavd, Beast HTTP + WebSocket client.
bisnav_add_test(server_api_test SOURCES server_api_test.cpp LIBS bisnav_core Boost::boost nlohmann_json::nlohmann_json Threads::Threads LABEL integration TIMEOUT 120)
target_compile_definitions(server_api_test PRIVATE BISNAVD_BIN="$<TARGET_FILE:bisnavd>" BOOST_BEAST_USE_STD_STRING_VIEW)
add_dependencies(server_api_test bisnavd)
bisnav_add_test(server_workflow_test SOURCES server_workflow_test.cpp LIBS bisnav_core Boost::boost nlohmann_json::nlohmann_json Threads::Threads LABEL integration TIMEOUT 150)
target_compile_definitions(server_workflow_test PRIVATE BISNAVD_BIN="$<TARGET_FILE:bisnavd>" BOOST_BEAST_USE_STD_STRING_VIEW)
add_dependencies(server_workflow_test bisnavd)
# Execution in simulation (issue 6): whole mission, crowd, blocked-lane replan.
bisnav_add_test(exec_mission_test SOURCES exec_mission_test.cpp LIBS bisnav_autonomous_driver bisnav_mapping_driver LABEL integration TIMEOUT 300)
bisnav_add_test(server_ws_load_test SOURCES server_ws_load_test.cpp LIBS bisnav_core Boost::boost nlohmann_json::nlohmann_json Threads::Threads LABEL integration TIMEOUT 120 RUN_SERIAL)
target_compile_definitions(server_ws_load_test PRIVATE BISNAVD_BIN="$<TARGET_FILE:bisnavd>" BOOST_BEAST_USE_STD_STRING_VIEW)
add_dependencies(server_ws_load_test bisnavd)
# bisnavd replanning (issue 7) and the CAN + SICK backends (socketpair CAN, SICK emulator).
bisnav_add_test(server_replan_test SOURCES server_replan_test.cpp LIBS bisnav_core Boost::boost nlohmann_json::nlohmann_json Threads::Threads LABEL integration TIMEOUT 150)
target_compile_definitions(server_replan_test PRIVATE BISNAVD_BIN="$<TARGET_FILE:bisnavd>" BOOST_BEAST_USE_STD_STRING_VIEW)
add_dependencies(server_replan_test bisnavd)
bisnav_add_test(server_backend_test SOURCES server_backend_test.cpp LIBS bisnav_can bisnav_laser Boost::boost nlohmann_json::nlohmann_json Threads::Threads LABEL integration TIMEOUT 120)
target_compile_definitions(server_backend_test PRIVATE BISNAVD_BIN="$<TARGET_FILE:bisnavd>" BOOST_BEAST_USE_STD_STRING_VIEW)
add_dependencies(server_backend_test bisnavd)
