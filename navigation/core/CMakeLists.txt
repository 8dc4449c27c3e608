add_library(bisnav_core STATIC result.cpp)
target_link_libraries(bisnav_core PUBLIC Eigen3::Eigen PRIVATE bisnav_warnings)
