# unit tests of avoidance
bisnav_add_test(avoidance_bayesian_test SOURCES bayesian_avoidance_test.cpp LIBS bisnav_avoidance)
