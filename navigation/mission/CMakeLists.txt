# navigation/mission — the operator workflow state machine (pure: no I/O, threads or clocks).
add_library(bisnav_mission STATIC mission_workflow.cpp)
target_link_libraries(bisnav_mission PUBLIC bisnav_core PRIVATE bisnav_warnings)
