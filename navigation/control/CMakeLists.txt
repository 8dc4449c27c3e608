# navigation/control — flat control law, TTB, selector with time control, replan triggers, final limiter
# (paper §2.6, §4; tech-notes §2.6, §4).
add_library(bisnav_control STATIC
  trajectory_reference.cpp
  flat_control_law.cpp
  trajectory_tracking_behaviour.cpp
  control_law_selector.cpp
  command_limiter.cpp
  replan_monitor.cpp
)
target_link_libraries(bisnav_control PUBLIC bisnav_core bisnav_kinematics PRIVATE bisnav_warnings)
