# navigation/perception — reflector/pole extraction (issue 4); sectors and tracks are appended by
# the execution engineer: add sources to the list below.
add_library(bisnav_perception STATIC
  landmark_extractor.cpp
  sectors.cpp
  tracks.cpp
)
target_link_libraries(bisnav_perception PUBLIC bisnav_core PRIVATE bisnav_warnings)
