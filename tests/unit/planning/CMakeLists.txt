# unit tests of planning (issue 5)
bisnav_add_test(planning_steering_test SOURCES steering_test.cpp LIBS bisnav_planning)
bisnav_add_test(planning_planner_test SOURCES planner_test.cpp LIBS bisnav_planning bisnav_distance_field)
bisnav_add_test(planning_grid_io_test SOURCES grid_io_test.cpp LIBS bisnav_grid_io bisnav_distance_field)
