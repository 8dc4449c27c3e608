# navigation/mapping — obstacle map (OctoMap behind a wrapper), pixmap export, grown map (issue 4).
add_library(bisnav_mapping STATIC obstacle_map.cpp map_export.cpp)
target_link_libraries(bisnav_mapping PUBLIC bisnav_core bisnav_distance_field
  PRIVATE ${OCTOMAP_LIBRARIES} opencv_core bisnav_warnings)
target_include_directories(bisnav_mapping PRIVATE ${OCTOMAP_INCLUDE_DIRS})

# ---- BEGIN planner-engineer block (issue 5): distance field, shared with map building ----
add_library(bisnav_distance_field STATIC distance_field.cpp)
target_link_libraries(bisnav_distance_field PUBLIC bisnav_core PRIVATE opencv_core opencv_imgproc bisnav_warnings)
# ---- END planner-engineer block ----
