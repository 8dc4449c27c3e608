# SocketCAN driver: bus I/O on any fd carrying struct can_frame, vehicle codec, VehiclePort.
add_library(bisnav_can STATIC can_bus.cpp vehicle_can.cpp)
target_link_libraries(bisnav_can PUBLIC bisnav_core PRIVATE bisnav_warnings)
