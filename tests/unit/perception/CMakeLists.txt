# tests/unit/perception (issue 4: landmark extraction; the execution engineer appends sectors/tracks)
bisnav_add_test(perception_landmark_extractor_test SOURCES landmark_extractor_test.cpp LIBS bisnav_perception)
bisnav_add_test(perception_sectors_test SOURCES sectors_test.cpp LIBS bisnav_perception)
bisnav_add_test(perception_tracks_test SOURCES tracks_test.cpp LIBS bisnav_perception)
