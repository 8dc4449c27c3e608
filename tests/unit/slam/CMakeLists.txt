# tests/unit/slam (issue 4)
bisnav_add_test(slam_gpf_test SOURCES gpf_test.cpp LIBS bisnav_slam)
bisnav_add_test(slam_correspondence_test SOURCES correspondence_test.cpp LIBS bisnav_slam)
bisnav_add_test(slam_landmark_log_test SOURCES landmark_log_test.cpp LIBS bisnav_maps)
