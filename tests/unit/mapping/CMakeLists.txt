# tests/unit/mapping (issue 4)
bisnav_add_test(mapping_obstacle_map_test SOURCES obstacle_map_test.cpp LIBS bisnav_mapping bisnav_grid_io)
bisnav_add_test(mapping_map_store_test SOURCES map_store_test.cpp LIBS bisnav_maps)
