# drivers/sim — the simulated vehicle backend (issue 3): world + spatial index, laser, vehicle
# actuators, odometry, pedestrians (replay + social force), collision accounting, Simulation.
add_library(bisnav_sim STATIC
  world.cpp
  laser.cpp
  vehicle.cpp
  odometry.cpp
  trajectory_replay.cpp
  social_force.cpp
  pedestrians_scripted.cpp
  collision.cpp
  simulation.cpp
)
target_link_libraries(bisnav_sim PUBLIC bisnav_kinematics bisnav_core PRIVATE bisnav_warnings)
