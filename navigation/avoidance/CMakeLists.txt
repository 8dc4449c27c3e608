# navigation/avoidance — Bayesian obstacle avoidance (paper §3, tech-notes §3).
add_library(bisnav_avoidance STATIC sector_sub_model.cpp bayesian_avoidance.cpp static_relief.cpp blind_zone_guard.cpp pedestrian_governor.cpp seen_free_memory.cpp crowd_creep.cpp)
target_link_libraries(bisnav_avoidance PUBLIC bisnav_core bisnav_perception PRIVATE bisnav_warnings)
