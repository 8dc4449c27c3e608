# CLI tests run the real executable.
bisnav_add_test(cli_kinematics_test SOURCES cli_kinematics_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_kinematics_test PRIVATE BISNAV_BIN="$<TARGET_FILE:bisnav>")
add_dependencies(cli_kinematics_test bisnav)
bisnav_add_test(cli_avoid_test SOURCES cli_avoid_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(cli_avoid_test PRIVATE BISNAV_BIN="$<TARGET_FILE:bisnav>")
add_dependencies(cli_avoid_test bisnav)
