# integration tests
bisnav_add_test(sim_determinism_test SOURCES sim_determinism_test.cpp LIBS bisnav_scenario LABEL integration)
