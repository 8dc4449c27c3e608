# navigation/planning — two-step flat planner (issue 5). OMPL is linked PRIVATE: no OMPL type in
# any public header (planner.hpp, steering.hpp, speed_profile.hpp, rs_baseline.hpp).
add_library(bisnav_planning
  steering.cpp
  footprint_checker.cpp
  local_planner.cpp
  disc_sweep.cpp
  rs_search.cpp
  cc_search.cpp
  cc_path.cpp
  speed_profile.cpp
  planner.cpp
  rs_baseline.cpp)
target_link_libraries(bisnav_planning
  PUBLIC bisnav_core bisnav_kinematics Eigen3::Eigen
  PRIVATE ${OMPL_LIBRARIES} Boost::serialization Boost::filesystem Boost::system bisnav_warnings)
target_include_directories(bisnav_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
