add_library(bisnav_kinematics STATIC vehicle_params.cpp vehicle_model.cpp)
target_link_libraries(bisnav_kinematics PUBLIC bisnav_core PRIVATE Boost::boost bisnav_warnings)
