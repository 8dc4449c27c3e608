# SICK laser: CoLa A telegram codec, TCP driver thread (LaserPort), in-process emulator for tests.
add_library(bisnav_laser STATIC sick_telegram.cpp sick_laser.cpp)
target_link_libraries(bisnav_laser PUBLIC bisnav_core Threads::Threads PRIVATE bisnav_warnings)
