# navigation/mapping — module targets (filled by its owner).

# ---- BEGIN planner-engineer block (issue 5): distance field, shared with map building ----
add_library(bisnav_distance_field STATIC distance_field.cpp)
target_link_libraries(bisnav_distance_field PUBLIC bisnav_core PRIVATE opencv_core opencv_imgproc bisnav_warnings)
# ---- END planner-engineer block ----
